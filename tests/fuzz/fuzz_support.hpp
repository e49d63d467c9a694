/**
 * @file fuzz_support.hpp
 * @brief What every fuzz target of tests/fuzz shares: the rule that bad
 *        input ends in an InputError and nothing else (issue 13), and the
 *        checks of what an accepted input must satisfy.
 *
 * libFuzzer counts as a failure a crash, a sanitizer report, a time-out and
 * an uncaught exception; fuzz_expect() turns "another exception than the
 * reader's InputError" and "a property of the result does not hold" into an
 * abort with a message, so that each is a finding with its input saved.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <typeinfo>

#include <unistd.h>

#include "engine/core/error.hpp"

namespace strapgrav::fuzz {

/// Aborts (a libFuzzer finding) with `what` when `ok` is false.
inline void fuzz_require(bool ok, const std::string& what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz property violated: %s\n", what.c_str());
  std::abort();
}

/**
 * @brief Runs `parse`; true when it returned, false when it threw an
 *        InputError (the expected refusal of bad input). Any other exception
 *        aborts with its type and message.
 */
template <class F>
bool fuzz_expect(const char* what, F&& parse) {
  try {
    parse();
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: threw %s (not InputError): %s\n", what, typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: threw a non-std exception\n", what);
    std::abort();
  }
}

/// The fuzzer's bytes as a string.
inline std::string fuzz_bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/**
 * @brief Writes `bytes` to this process's scratch file and returns its path:
 *        the readers the processing uses open files by path (their own byte
 *        source and buffering), a path of its own.
 */
inline std::string fuzz_scratch_file(const std::string& bytes, const char* suffix) {
  static const std::string dir = [] {
    const char* t = std::getenv("TMPDIR");
    return std::string(t != nullptr && *t != '\0' ? t : "/tmp");
  }();
  const std::string path = dir + "/strapgrav-fuzz-" + std::to_string(getpid()) + suffix;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

}  // namespace strapgrav::fuzz
