/**
 * @file crypto.hpp
 * @brief SHA-256 (libcrypto EVP) and random token secrets.
 */
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace strapgrav::api {

/// Incremental SHA-256.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  /// Feeds bytes.
  void update(const void* data, std::size_t size);
  /// Finishes and returns the lower-case hex digest; the object is reset.
  std::string hex();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Hex SHA-256 of a string.
std::string sha256_hex(std::string_view data);

/// A new random token secret: "sgt_" + 43 base64url characters (256 bits).
std::string random_token();

}  // namespace strapgrav::api
