/**
 * @file random_streams.hpp
 * @brief The random number streams of the sensor error generators (IMU and
 *        GNSS): decorrelated stream seeds from one master seed, and a
 *        platform-independent N(0,1) stream.
 */
#pragma once

#include <cstdint>
#include <random>

namespace strapgrav::detail {

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): decorrelated stream seeds.
[[nodiscard]] std::uint64_t splitmix64(std::uint64_t x);

/// Seed of stream `stream` of master seed `seed`; `salt` keeps the streams
/// of different generators (IMU, GNSS) apart for the same master seed.
[[nodiscard]] std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t salt);

/// A normal N(0,1) stream: Box–Muller on the 53-bit uniforms of a
/// std::mt19937_64 (explicit, so that every platform draws the same
/// numbers; std::normal_distribution is implementation-defined).
struct NormalStream {
  std::mt19937_64 eng;     ///< the engine (seed it with stream_seed())
  bool has_spare = false;  ///< the second Box–Muller value is waiting
  double spare = 0.0;      ///< that value

  /// The next N(0,1) number.
  double next();
  /// Uniform in [0, 1) from the 53 high bits of the next engine output.
  double uniform();
};

}  // namespace strapgrav::detail
