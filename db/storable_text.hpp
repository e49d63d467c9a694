/**
 * @file storable_text.hpp
 * @brief Text a PostgreSQL `text` column can hold, from messages the service
 *        does not control (a child process's error or stage, which may quote
 *        the bytes of a file).
 *
 * A UTF-8 database refuses bytes that are not UTF-8 (SQLSTATE 22021) and
 * libpq cuts a text parameter at its first NUL: a job whose error message
 * quoted a raw byte could not even be marked failed (issue 13, item 2).
 */
#pragma once

#include <string>
#include <string_view>

namespace strapgrav::db {

/**
 * @brief `s` with every byte that does not begin a well-formed UTF-8 sequence
 *        (RFC 3629 §4: no overlong forms, no surrogates, nothing above
 *        U+10FFFF) and every NUL replaced by U+FFFD; valid text is unchanged.
 */
std::string storable_text(std::string_view s);

}  // namespace strapgrav::db
