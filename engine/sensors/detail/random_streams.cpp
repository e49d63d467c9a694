// Random number streams of the sensor error generators (see random_streams.hpp).
#include "engine/sensors/detail/random_streams.hpp"

#include <cmath>

namespace strapgrav::detail {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream, std::uint64_t salt) {
  return splitmix64(splitmix64(seed) ^ splitmix64(stream + salt));
}

double NormalStream::uniform() { return static_cast<double>(eng() >> 11) * 0x1.0p-53; }

double NormalStream::next() {
  if (has_spare) {
    has_spare = false;
    return spare;
  }
  // Box–Muller: u1 ∈ (0, 1] so that log(u1) is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * M_PI * u2;
  spare = r * std::sin(a);
  has_spare = true;
  return r * std::cos(a);
}

}  // namespace strapgrav::detail
