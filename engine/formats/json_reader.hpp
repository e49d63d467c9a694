/**
 * @file json_reader.hpp
 * @brief Strict reading of JSON documents (scenarios, configs, calibrations):
 *        every error names the field by its path, unknown keys are errors.
 */
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/formats/json_text.hpp"

namespace strapgrav {


/**
 * @brief A view of one JSON object at a path (e.g. "scenario.imu.accel.bias"),
 *        that records which keys were read so that unknown keys can be refused.
 */
class JsonObject {
 public:
  /// @param j must be an object, else InputError naming `path`
  JsonObject(const nlohmann::json& j, std::string path);

  /// Path of a member, for messages.
  [[nodiscard]] std::string path_of(const std::string& key) const;
  /// True when the key is present (and marks it as known).
  [[nodiscard]] bool has(const std::string& key);

  /// Required number; optional bounds are inclusive.
  double number(const std::string& key, std::optional<double> min = {},
                std::optional<double> max = {});
  /// Optional number with a default.
  double number_or(const std::string& key, double def, std::optional<double> min = {},
                   std::optional<double> max = {});
  /// Required non-negative integer.
  long integer(const std::string& key, std::optional<long> min = {}, std::optional<long> max = {});
  /// Optional integer with a default.
  long integer_or(const std::string& key, long def, std::optional<long> min = {},
                  std::optional<long> max = {});
  /// Optional boolean with a default.
  bool boolean_or(const std::string& key, bool def);
  /// Required string.
  std::string string(const std::string& key);
  /// Optional string with a default; `allowed` (if not empty) lists the values.
  std::string string_or(const std::string& key, const std::string& def,
                        const std::vector<std::string>& allowed = {});
  /// Fixed-length array of numbers.
  std::vector<double> numbers(const std::string& key, std::size_t n);
  /// Optional fixed-length array of numbers.
  std::vector<double> numbers_or(const std::string& key, std::vector<double> def);
  /// Optional per-axis triple: one number for all three axes or an array of
  /// three; each finite and ≥ min when given. `axes` names them in the
  /// message ("x, y, z", "n, e, d").
  std::array<double, 3> triple_or(const std::string& key, const std::array<double, 3>& def,
                                  std::optional<double> min = {}, const std::string& axes = "x, y, z");
  /// Array of numbers of any length (≥ min_len).
  std::vector<double> number_list(const std::string& key, std::size_t min_len = 0);
  /// Sub-object (required).
  JsonObject object(const std::string& key);
  /// Array of objects.
  std::vector<JsonObject> objects(const std::string& key);
  /// Raw member (marks it known); nullptr if absent.
  const nlohmann::json* raw(const std::string& key);

  /// Throws InputError naming the first key that was never read; when a key
  /// this object was asked for is within a small edit distance, the message
  /// says "did you mean" it (a misspelt key is the usual cause).
  void finish() const;

  /// Throws InputError "path.key: reason".
  [[noreturn]] void fail(const std::string& key, const std::string& reason) const;

  /// The path of this object.
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  const nlohmann::json& j_;
  std::string path_;
  std::vector<std::string> known_;
  std::vector<std::string> asked_;  ///< every key looked up, present or not
  /// Records that `key` is one this object knows; true when it is present.
  bool contains(const std::string& key);
  const nlohmann::json& get(const std::string& key);
  double check_range(const std::string& key, double v, std::optional<double> min,
                     std::optional<double> max) const;
};

/// Reads and parses a JSON file strictly (parse_json_text); errors name the file.
nlohmann::json read_json_file(const std::string& path);

}  // namespace strapgrav
