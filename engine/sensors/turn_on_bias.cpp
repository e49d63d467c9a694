// Turn-on bias repeatability (see turn_on_bias.hpp).
#include "engine/sensors/turn_on_bias.hpp"

#include "engine/core/units.hpp"
#include "engine/sensors/detail/random_streams.hpp"

namespace strapgrav {

namespace {

/// Salt of the turn-on streams (detail::stream_seed), apart from the IMU's
/// in-run streams (imu_error_generator.cpp) for the same seed.
constexpr std::uint64_t kTurnOnStreamSalt = 0x70b1a5ULL;

}  // namespace

TurnOnBiasSpread turn_on_bias_spread_from_json(JsonObject& o) {
  TurnOnBiasSpread s;
  s.accel_ug = o.number_or("accel_ug", s.accel_ug, 0.0, 1e5);
  s.gyro_deg_per_h = o.number_or("gyro_deg_per_h", s.gyro_deg_per_h, 0.0, 1e3);
  o.finish();
  return s;
}

nlohmann::json to_json(const TurnOnBiasSpread& s) {
  return {{"accel_ug", s.accel_ug}, {"gyro_deg_per_h", s.gyro_deg_per_h}};
}

ImuErrorSpec draw_turn_on_biases(const ImuErrorSpec& nominal, const TurnOnBiasSpread& spread, std::uint64_t seed) {
  ImuErrorSpec s = nominal;
  if (s.ideal) return s;
  detail::NormalStream accel, gyro;
  accel.eng.seed(detail::stream_seed(seed, 0, kTurnOnStreamSalt));
  gyro.eng.seed(detail::stream_seed(seed, 1, kTurnOnStreamSalt));
  for (int k = 0; k < 3; ++k) {
    if (spread.accel_ug > 0.0) s.accel.bias[k] += spread.accel_ug * kMicroG_mps2 * accel.next();
    if (spread.gyro_deg_per_h > 0.0) s.gyro.bias[k] += spread.gyro_deg_per_h * kDegPerHour_radps * gyro.next();
  }
  return s;
}

}  // namespace strapgrav
