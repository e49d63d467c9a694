/**
 * @file atomic_file.hpp
 * @brief Writing an output file whole or not at all: the content goes to a
 *        temporary file beside the target, which is renamed over it only
 *        once everything is written (rename(2) within one directory is
 *        atomic), so bad input or a full disk never leaves a half-written
 *        product behind.
 */
#pragma once

#include <string>
#include <string_view>

namespace strapgrav {

/**
 * @brief Writes `content` to `path` through a temporary file in the same
 *        directory and a rename.
 * @throws InputError naming the path when the file cannot be written (the
 *         temporary is removed and an existing `path` is left as it was)
 */
void write_file_atomically(const std::string& path, std::string_view content);

}  // namespace strapgrav
