/**
 * @file error.hpp
 * @brief The engine's error for bad input (files, documents, configs): the
 *        message names the file and line or the field path, and `field()`
 *        carries the field path on its own so that callers (the HTTP API)
 *        need not parse the message.
 */
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace strapgrav {

/// Input that does not satisfy its format or schema.
class InputError : public std::runtime_error {
 public:
  /// A message that names its place itself (e.g. "imu.csv:3: …"); no field.
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  /// An error of one field: what() is "FIELD: REASON", field() is FIELD.
  InputError(std::string field, const std::string& reason)
      : std::runtime_error(field + ": " + reason), field_(std::move(field)) {}
  /// The field path ("config.filter.length_s"), empty when the error is not a field's.
  [[nodiscard]] const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

}  // namespace strapgrav
