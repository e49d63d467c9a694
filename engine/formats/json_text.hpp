/**
 * @file json_text.hpp
 * @brief Strict parsing of JSON text: what nlohmann::json accepts silently or
 *        reports without a place is refused naming the field by its path.
 *
 * nlohmann::json keeps the last of duplicate keys, keeps "\u0000" inside a
 * std::string (which every C interface then truncates: "orgA\u0000evil"
 * became "orgA", issue 13) and reports a number beyond double range
 * ("1e999", out_of_range 406) without saying where it is. The parser here
 * follows the path of each event (a parser callback) to name it.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/core/error.hpp"

namespace strapgrav {

/**
 * @brief Parses JSON text; line (//) and block comments are allowed.
 *
 * Throws InputError: "WHAT: invalid JSON: …" for a syntax error (and for bytes
 * that are not UTF-8); with field() the path ("imu.serial", "lever_arm_m[1]",
 * empty for the top level) for a duplicate key, a key or string holding NUL
 * (U+0000), or a number beyond the range of a double. `what` names the text
 * (a file, "body") in every message.
 */
nlohmann::json parse_json_text(const std::string& text, const std::string& what);

}  // namespace strapgrav
