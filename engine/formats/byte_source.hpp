/**
 * @file byte_source.hpp
 * @brief A source of bytes read in large blocks: a file, bytes in memory or
 *        a stream (an upload being validated), so that each binary reader
 *        has one decoding path whatever the bytes come from.
 */
#pragma once

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>
#include <istream>
#include <memory>
#include <string>

#include "engine/core/error.hpp"

namespace strapgrav {

/// Fills `dst` with up to `n` bytes and returns how many; fewer than `n`
/// only at the end of the source (0 once it is exhausted).
using ByteSource = std::function<std::size_t(char* dst, std::size_t n)>;

/// The bytes of a file opened for binary reading; InputError "PATH: cannot open".
inline ByteSource file_byte_source(const std::string& path) {
  std::shared_ptr<FILE> f(std::fopen(path.c_str(), "rb"), [](FILE* p) {
    if (p != nullptr) std::fclose(p);
  });
  if (!f) throw InputError(path + ": cannot open");
  return [f](char* dst, std::size_t n) { return std::fread(dst, 1, n, f.get()); };
}

/// The bytes of a string that outlives the source.
inline ByteSource memory_byte_source(const std::string& bytes) {
  auto at = std::make_shared<std::size_t>(0);
  return [&bytes, at](char* dst, std::size_t n) {
    const std::size_t k = std::min(n, bytes.size() - *at);
    std::memcpy(dst, bytes.data() + *at, k);
    *at += k;
    return k;
  };
}

/// The bytes of a stream that outlives the source; InputError naming `name` on a read error.
inline ByteSource stream_byte_source(std::istream& in, const std::string& name) {
  return [&in, name](char* dst, std::size_t n) {
    std::size_t got = 0;
    // A stream may hand out less than asked before its end (a pipe, an upload): read until full or at the end.
    while (got < n && in) {
      in.read(dst + got, static_cast<std::streamsize>(n - got));
      got += static_cast<std::size_t>(in.gcount());
    }
    if (in.bad()) throw InputError(name + ": read error");
    return got;
  };
}

}  // namespace strapgrav
