// IMU error model: the noise terms through the Allan deviation (white noise
// at τ = 1 s, bias-instability floor, rate random walk), the deterministic
// terms exactly (scale, asymmetry, misalignment, thermal bias and scale,
// quantization, time offset), determinism, profiles, the temperature profile
// and strict JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "engine/math/allan.hpp"
#include "engine/sensors/imu_error_generator.hpp"
#include "engine/sensors/imu_error_spec.hpp"
#include "engine/sensors/temperature_profile.hpp"

using namespace strapgrav;

namespace {

/// Only the errors switched on explicitly.
ImuErrorSpec zero_spec() {
  ImuErrorSpec s = imu_profile("ideal");
  s.ideal = false;
  s.profile = "custom";
  return s;
}

/// Rates (increment / dt) of the measured output for zero truth increments.
struct RateSeries {
  std::array<std::vector<double>, 3> accel;  ///< m/s²
  std::array<std::vector<double>, 3> gyro;   ///< rad/s
};

/// Which triads run_zero_truth() keeps (long series are large).
enum class Keep { kBoth, kAccel, kGyro };

RateSeries run_zero_truth(const ImuErrorSpec& s, double dt_s, double duration_s, std::uint64_t seed,
                          Keep keep = Keep::kBoth, double temp_c = 20.0) {
  ImuErrorGenerator g(s, dt_s, seed);
  const auto n = static_cast<std::size_t>(duration_s / dt_s);
  const bool accel = keep != Keep::kGyro;
  const bool gyro = keep != Keep::kAccel;
  RateSeries r;
  for (std::size_t k = 0; k < 3; ++k) {
    if (accel) r.accel[k].reserve(n);
    if (gyro) r.gyro[k].reserve(n);
  }
  ImuSample truth;
  for (std::size_t i = 0; i < n; ++i) {
    truth.time_s = static_cast<double>(i + 1) * dt_s;
    const ImuSample m = g.apply(truth, temp_c);
    for (int k = 0; k < 3; ++k) {
      if (accel) r.accel[static_cast<std::size_t>(k)].push_back(m.dv_mps[k] / dt_s);
      if (gyro) r.gyro[static_cast<std::size_t>(k)].push_back(m.dtheta_rad[k] / dt_s);
    }
  }
  return r;
}

/// ADEV at τ = 1 s.
double adev_1s(const std::vector<double>& rate, double dt_s) {
  return allan_deviation_at(rate, dt_s, static_cast<std::size_t>(std::llround(1.0 / dt_s))).adev;
}

/**
 * The bias-instability floor as read from an Allan curve: the maximum, over
 * τ ∈ [τ_c/2, 5τ_c] (around the Gauss–Markov maximum at 1.89·τ_c), of the
 * ADEV with the white-noise and random-walk parts (known from the spec)
 * removed in quadrature (independent processes add in variance), divided by
 * 0.664 to give B. Also returns the raw maximum (nothing removed) / 0.664.
 */
std::pair<double, double> bias_instability_from_adev(const std::vector<double>& rate, double dt_s,
                                                     const TriadErrorSpec& t, int axis) {
  double best = 0.0;
  double raw = 0.0;
  // 20 cluster sizes per decade over the window, each O(N).
  const double m0 = 0.5 * t.bias_corr_time_s / dt_s;
  for (int i = 0; i <= 20; ++i) {
    const auto m = static_cast<std::size_t>(std::llround(m0 * std::pow(10.0, i / 20.0)));
    const AllanPoint p = allan_deviation_at(rate, dt_s, m);
    const double white = t.white_noise[axis] * t.white_noise[axis] / p.tau_s;
    const double rrw = t.random_walk[axis] * t.random_walk[axis] * p.tau_s / 3.0;
    best = std::max(best, std::sqrt(std::max(0.0, p.adev * p.adev - white - rrw)));
    raw = std::max(raw, p.adev);
  }
  return {best / kFlickerAdevPerBiasInstability, raw / kFlickerAdevPerBiasInstability};
}

void expect_spec_near(const ImuErrorSpec& a, const ImuErrorSpec& b) {
  EXPECT_EQ(a.profile, b.profile);
  EXPECT_EQ(a.ideal, b.ideal);
  EXPECT_DOUBLE_EQ(a.time_offset_s, b.time_offset_s);
  for (const auto& [ta, tb] : {std::pair{&a.accel, &b.accel}, std::pair{&a.gyro, &b.gyro}}) {
    auto near = [](const auto& x, const auto& y) {
      EXPECT_LE((x - y).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + x.cwiseAbs().maxCoeff()));
    };
    near(ta->bias, tb->bias);
    near(ta->bias_instability, tb->bias_instability);
    near(ta->random_walk, tb->random_walk);
    near(ta->white_noise, tb->white_noise);
    near(ta->scale_ppm, tb->scale_ppm);
    near(ta->scale_negative_ppm, tb->scale_negative_ppm);
    near(ta->misalignment_rad, tb->misalignment_rad);
    EXPECT_DOUBLE_EQ(ta->bias_corr_time_s, tb->bias_corr_time_s);
    EXPECT_DOUBLE_EQ(ta->quantization, tb->quantization);
    for (std::size_t k = 0; k < 3; ++k) {
      for (double temp : {-10.0, 5.0, 20.0, 33.3, 60.0}) {
        EXPECT_NEAR(ta->bias_vs_temp[k].value(temp), tb->bias_vs_temp[k].value(temp),
                    1e-12 * (1.0 + std::abs(ta->bias_vs_temp[k].value(temp))));
        EXPECT_NEAR(ta->scale_vs_temp_ppm[k].value(temp), tb->scale_vs_temp_ppm[k].value(temp),
                    1e-12 * (1.0 + std::abs(ta->scale_vs_temp_ppm[k].value(temp))));
      }
    }
  }
}

std::string json_error(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  JsonObject o(j, "scenario.imu");
  try {
    (void)imu_error_spec_from_json(o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

// --------------------------------------------------------------- noise terms

TEST(ImuErrorModel, AdevAtOneSecondGivesVrwAndArw) {
  // 100 Hz, 1 h: 3600 clusters at τ = 1 s, statistical 1-σ ≈ 1.2 %.
  for (const std::string profile : {"navigation-grade", "tactical-grade"}) {
    const ImuErrorSpec s = imu_profile(profile);
    const double dt = 0.01;
    const RateSeries r = run_zero_truth(s, dt, 3600.0, 11);
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double ra = adev_1s(r.accel[i], dt) / s.accel.white_noise[k];
      const double rg = adev_1s(r.gyro[i], dt) / s.gyro.white_noise[k];
      EXPECT_NEAR(ra, 1.0, 0.10) << profile << " accel axis " << k;
      EXPECT_NEAR(rg, 1.0, 0.10) << profile << " gyro axis " << k;
      std::cout << "[ measured ] " << profile << " axis " << k
                << ": ADEV(1 s)/VRW = " << ra << ", ADEV(1 s)/ARW = " << rg << "\n";
    }
  }
}

namespace {

/// Runs the floor check of one profile; `axes` the axes tested, `cycles`
/// the series length in units of the Gauss–Markov peak time 1.89·τ_c.
void check_floor(const std::string& profile, const std::vector<int>& axes, double cycles) {
  const ImuErrorSpec s = imu_profile(profile);
  // The floor lies at τ ≈ 1.9·τ_c ≫ 1 s, so the generator runs at a low rate
  // (its Gauss–Markov discretisation is exact at any dt, the white noise
  // σ = N√dt): 720 samples per correlation time for both triads.
  struct Case {
    const TriadErrorSpec* t;
    bool accel;
    double dt;
  };
  for (const Case c : {Case{&s.accel, true, s.accel.bias_corr_time_s / 720.0}, Case{&s.gyro, false, s.gyro.bias_corr_time_s / 720.0}}) {
    const double duration = cycles * kGaussMarkovPeakTauPerCorrTime * c.t->bias_corr_time_s;
    const RateSeries r = run_zero_truth(s, c.dt, duration, 5, c.accel ? Keep::kAccel : Keep::kGyro);
    for (int k : axes) {
      const auto& series = c.accel ? r.accel[static_cast<std::size_t>(k)]
                                   : r.gyro[static_cast<std::size_t>(k)];
      const auto [b, raw] = bias_instability_from_adev(series, c.dt, *c.t, k);
      EXPECT_NEAR(b / c.t->bias_instability[k], 1.0, 0.10)
          << profile << (c.accel ? " accel" : " gyro") << " axis " << k;
      std::cout << "[ measured ] " << profile << (c.accel ? " accel" : " gyro") << " axis " << k
                << ": B from ADEV floor / B = " << b / c.t->bias_instability[k]
                << " (raw maximum, white noise not removed: " << raw / c.t->bias_instability[k]
                << ")\n";
    }
  }
}

}  // namespace

TEST(ImuErrorModel, AdevFloorGivesBiasInstability) {
  // 1000 peak times (nav gyro: 158 days at 0.1 Hz): statistical scatter of
  // the floor ≈ 3 % (seen over seeds), against the 10 % tolerance.
  check_floor("navigation-grade", {0, 1, 2}, 1000.0);
  check_floor("tactical-grade", {0, 1, 2}, 1000.0);
}

TEST(ImuErrorModel, AdevFloorGivesBiasInstability_Long) {
  // 3000 peak times: scatter ≈ 2 %.
  check_floor("navigation-grade", {0, 1, 2}, 3000.0);
  check_floor("tactical-grade", {0, 1, 2}, 3000.0);
}

TEST(ImuErrorModel, GaussMarkovConstantsAndStationaryStart) {
  // The peak of f(x) = (2x − 3 + 4e^{−x} − e^{−2x})/x² by golden section.
  auto f = [](double x) { return (2 * x - 3 + 4 * std::exp(-x) - std::exp(-2 * x)) / (x * x); };
  double a = 0.5;
  double b = 5.0;
  const double gr = (std::sqrt(5.0) - 1.0) / 2.0;
  for (int i = 0; i < 200; ++i) {
    const double c = b - gr * (b - a);
    const double d = a + gr * (b - a);
    (f(c) > f(d) ? b : a) = (f(c) > f(d) ? d : c);
  }
  EXPECT_NEAR(0.5 * (a + b), kGaussMarkovPeakTauPerCorrTime, 1e-7);
  EXPECT_NEAR(std::sqrt(f(0.5 * (a + b))), kGaussMarkovPeakAdevPerSigma, 1e-12);
  EXPECT_NEAR(kFlickerAdevPerBiasInstability, std::sqrt(2.0 * std::log(2.0) / M_PI), 1e-13);
  // The bias state is stationary from the first sample: σ(b) over many
  // generators at the first sample = 1.076·B.
  ImuErrorSpec s = zero_spec();
  s.accel.bias_instability = Eigen::Vector3d::Constant(10.0 * kMicroG_mps2);
  double ss = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    ImuErrorGenerator g(s, 0.01, static_cast<std::uint64_t>(i));
    (void)g.apply(ImuSample{}, 20.0);
    ss += g.last_accel_bias_mps2().squaredNorm() / 3.0;
  }
  EXPECT_NEAR(std::sqrt(ss / n) / (kGaussMarkovSigmaPerBiasInstability * 10.0 * kMicroG_mps2), 1.0,
              0.02);
}

TEST(ImuErrorModel, RateRandomWalkSlope) {
  // ADEV = K·√(τ/3) well above the sample interval.
  ImuErrorSpec s = zero_spec();
  s.accel.random_walk = Eigen::Vector3d::Constant(2.0 * kMicroG_mps2);  // 2 µg/√s
  s.gyro.random_walk = Eigen::Vector3d::Constant(0.01 * kDegPerHourPerRootHour_radpsprts);
  const double dt = 1.0;
  const RateSeries r = run_zero_truth(s, dt, 4e5, 3);
  for (std::size_t m : {30u, 300u, 3000u}) {
    const AllanPoint pa = allan_deviation_at(r.accel[2], dt, m);
    const AllanPoint pg = allan_deviation_at(r.gyro[0], dt, m);
    EXPECT_NEAR(pa.adev / (s.accel.random_walk[2] * std::sqrt(pa.tau_s / 3.0)), 1.0, 0.10) << m;
    EXPECT_NEAR(pg.adev / (s.gyro.random_walk[0] * std::sqrt(pg.tau_s / 3.0)), 1.0, 0.10) << m;
  }
}

// --------------------------------------------------------- deterministic terms

TEST(ImuErrorModel, ScaleAsymmetryMisalignmentExact) {
  ImuErrorSpec s = zero_spec();
  s.accel.scale_ppm = Eigen::Vector3d(100.0, -200.0, 50.0);
  s.accel.scale_negative_ppm = Eigen::Vector3d(10.0, 20.0, 30.0);
  s.accel.misalignment_rad << 7.0, 1e-4, -2e-4,  //
      3e-4, 7.0, 5e-5,                           //
      -1e-4, 2e-4, 7.0;                          // diagonal (7) ignored
  s.gyro.scale_ppm = Eigen::Vector3d(-5.0, 0.0, 8.0);
  s.gyro.misalignment_rad(2, 0) = 1e-5;
  ImuErrorGenerator g(s, 0.01, 1);
  ImuSample truth;
  truth.time_s = 100.0;
  truth.dv_mps = Eigen::Vector3d(0.01, -0.02, -0.098);
  truth.dtheta_rad = Eigen::Vector3d(1e-4, -2e-4, 3e-4);
  const ImuSample m = g.apply(truth, 20.0);
  const Eigen::Vector3d x = truth.dv_mps;
  const Eigen::Vector3d expect_dv(
      x[0] * (1 + 100e-6) + 1e-4 * x[1] - 2e-4 * x[2],
      x[1] * (1 - 200e-6) + 20e-6 * x[1] + 3e-4 * x[0] + 5e-5 * x[2],
      x[2] * (1 + 50e-6) + 30e-6 * x[2] - 1e-4 * x[0] + 2e-4 * x[1]);
  EXPECT_LT((m.dv_mps - expect_dv).cwiseAbs().maxCoeff(), 1e-16);  // ~1 ulp of 0.1
  const Eigen::Vector3d w = truth.dtheta_rad;
  const Eigen::Vector3d expect_dth(w[0] * (1 - 5e-6), w[1], w[2] * (1 + 8e-6) + 1e-5 * w[0]);
  EXPECT_LT((m.dtheta_rad - expect_dth).cwiseAbs().maxCoeff(), 1e-19);
  // The asymmetry acts on negative readings only.
  truth.dv_mps = -truth.dv_mps;
  const ImuSample m2 = g.apply(truth, 20.0);
  EXPECT_NEAR(m2.dv_mps[0], -x[0] * (1 + 100e-6 + 10e-6) - 1e-4 * x[1] + 2e-4 * x[2], 1e-16);
}

TEST(ImuErrorModel, ThermalBiasAndScale) {
  // Polynomial: value = Σ c_k (T − ref)^(k+1).
  TemperaturePoly p;
  p.ref_c = 20.0;
  p.coeffs = {2.0, 0.5, -0.01};
  EXPECT_DOUBLE_EQ(p.value(20.0), 0.0);
  EXPECT_NEAR(p.value(30.0), 2.0 * 10 + 0.5 * 100 - 0.01 * 1000, 1e-12);
  EXPECT_NEAR(p.value(15.0), 2.0 * -5 + 0.5 * 25 - 0.01 * -125, 1e-12);
  // Table: linear interpolation, held at the ends.
  TemperaturePoly t;
  t.table_c = {0.0, 10.0, 30.0};
  t.table_value = {1.0, 3.0, -1.0};
  EXPECT_DOUBLE_EQ(t.value(-5.0), 1.0);
  EXPECT_DOUBLE_EQ(t.value(5.0), 2.0);
  EXPECT_DOUBLE_EQ(t.value(10.0), 3.0);
  EXPECT_DOUBLE_EQ(t.value(25.0), 0.0);
  EXPECT_DOUBLE_EQ(t.value(40.0), -1.0);
  EXPECT_TRUE(TemperaturePoly{}.empty());
  EXPECT_DOUBLE_EQ(TemperaturePoly{}.value(50.0), 0.0);

  ImuErrorSpec s = zero_spec();
  const double dt = 0.005;
  s.accel.bias = Eigen::Vector3d(0.0, 0.0, 5.0 * kMicroG_mps2);
  s.accel.bias_vs_temp[2].ref_c = 20.0;
  s.accel.bias_vs_temp[2].coeffs = {1.5 * kMicroG_mps2, 0.02 * kMicroG_mps2};
  s.accel.scale_vs_temp_ppm[2].table_c = {0.0, 40.0};
  s.accel.scale_vs_temp_ppm[2].table_value = {-20.0, 20.0};
  s.gyro.bias_vs_temp[0].coeffs = {0.01 * kDegPerHour_radps};
  ImuErrorGenerator g(s, dt, 1);
  ImuSample truth;
  truth.dv_mps = Eigen::Vector3d(0.0, 0.0, -9.81 * dt);
  for (double temp : {10.0, 20.0, 35.0}) {
    const ImuSample m = g.apply(truth, temp);
    const double bias = (5.0 + 1.5 * (temp - 20) + 0.02 * (temp - 20) * (temp - 20)) * kMicroG_mps2;
    const double scale_ppm = -20.0 + 40.0 * temp / 40.0;
    EXPECT_NEAR(m.dv_mps.z(), truth.dv_mps.z() * (1 + scale_ppm * 1e-6) + bias * dt, 1e-17) << temp;
    EXPECT_NEAR(m.dtheta_rad.x(), 0.01 * kDegPerHour_radps * (temp - 20) * dt, 1e-22) << temp;
    EXPECT_DOUBLE_EQ(m.temp_c, temp);
    EXPECT_NEAR(g.last_accel_bias_mps2().z(), bias, 1e-18);
  }
  // No temperature: thermal terms off, NaN passed on.
  const ImuSample mn = g.apply(truth, kNaN);
  EXPECT_NEAR(mn.dv_mps.z(), truth.dv_mps.z() + 5.0 * kMicroG_mps2 * dt, 1e-17);
  EXPECT_TRUE(std::isnan(mn.temp_c));
}

TEST(ImuErrorModel, QuantizationPreservesSums) {
  ImuErrorSpec s = imu_profile("tactical-grade");
  ImuErrorSpec q = s;
  q.accel.quantization = 1e-4;  // m/s
  q.gyro.quantization = 1e-6;   // rad
  const double dt = 0.01;
  ImuErrorGenerator gs(s, dt, 9);  // same seed: the same noise, unquantized
  ImuErrorGenerator gq(q, dt, 9);
  Eigen::Vector3d sum_s_dv = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_q_dv = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_s_dth = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_q_dth = Eigen::Vector3d::Zero();
  ImuSample truth;
  for (int i = 0; i < 20000; ++i) {
    truth.time_s = i * dt;
    truth.dv_mps = Eigen::Vector3d(0.3 * std::sin(0.01 * i), 0.05, -9.81) * dt;
    truth.dtheta_rad = Eigen::Vector3d(0.01 * std::cos(0.02 * i), -0.002, 0.0) * dt;
    const ImuSample a = gs.apply(truth, 25.0);
    const ImuSample b = gq.apply(truth, 25.0);
    sum_s_dv += a.dv_mps;
    sum_q_dv += b.dv_mps;
    sum_s_dth += a.dtheta_rad;
    sum_q_dth += b.dtheta_rad;
    for (int k = 0; k < 3; ++k) {
      const double lsb_dv = b.dv_mps[k] / q.accel.quantization;
      const double lsb_dth = b.dtheta_rad[k] / q.gyro.quantization;
      ASSERT_NEAR(lsb_dv, std::round(lsb_dv), 1e-6) << "output is a whole number of LSBs";
      ASSERT_NEAR(lsb_dth, std::round(lsb_dth), 1e-6);
      ASSERT_LE(std::abs(b.dv_mps[k] - a.dv_mps[k]), 1.5 * q.accel.quantization);
    }
    // Sums agree to half an LSB (plus round-off of the sums) at every step.
    ASSERT_LE((sum_q_dv - sum_s_dv).cwiseAbs().maxCoeff(), 0.5 * q.accel.quantization + 1e-12);
    ASSERT_LE((sum_q_dth - sum_s_dth).cwiseAbs().maxCoeff(), 0.5 * q.gyro.quantization + 1e-14);
  }
}

TEST(ImuErrorModel, TimeOffsetIdealAndDeterminism) {
  ImuErrorSpec s = imu_profile("navigation-grade");
  s.time_offset_s = 0.0025;
  ImuErrorGenerator a(s, 0.01, 77);
  ImuErrorGenerator b(s, 0.01, 77);
  ImuErrorGenerator c(s, 0.01, 78);
  ImuSample truth;
  truth.time_s = 1000.0;
  truth.dv_mps = Eigen::Vector3d(0.001, 0.0, -0.0981);
  const ImuSample ma = a.apply(truth, 30.0);
  const ImuSample mb = b.apply(truth, 30.0);
  const ImuSample mc = c.apply(truth, 30.0);
  EXPECT_DOUBLE_EQ(ma.time_s, 1000.0025);
  EXPECT_EQ(ma.dv_mps, mb.dv_mps);
  EXPECT_EQ(ma.dtheta_rad, mb.dtheta_rad);
  EXPECT_NE(ma.dv_mps, mc.dv_mps);

  // Switching the white noise off leaves the bias realisation unchanged
  // (independent random streams).
  ImuErrorSpec quiet = s;
  quiet.accel.white_noise.setZero();
  ImuErrorGenerator d(quiet, 0.01, 77);
  ImuErrorGenerator e(s, 0.01, 77);
  for (int i = 0; i < 1000; ++i) {
    (void)d.apply(truth, 30.0);
    (void)e.apply(truth, 30.0);
  }
  EXPECT_EQ(d.last_accel_bias_mps2(), e.last_accel_bias_mps2());

  ImuErrorGenerator ideal(imu_profile("ideal"), 0.01, 1);
  const ImuSample mi = ideal.apply(truth, 31.0);
  EXPECT_EQ(mi.dv_mps, truth.dv_mps);
  EXPECT_EQ(mi.dtheta_rad, truth.dtheta_rad);
  EXPECT_EQ(mi.time_s, truth.time_s);
  EXPECT_EQ(mi.temp_c, 31.0);
  EXPECT_THROW(ImuErrorGenerator(s, 0.0, 1), InputError);
}

TEST(ImuErrorModel, Profiles) {
  const ImuErrorSpec nav = imu_profile("navigation-grade");
  EXPECT_NEAR(nav.accel.white_noise.z() / kMicroG_mps2, 4.0, 1e-12);
  EXPECT_NEAR(nav.accel.bias_instability.z() / kMicroG_mps2, 1.0, 1e-12);  // navigation_grade(): from the Chile closures
  EXPECT_NEAR(nav.accel.bias_corr_time_s, 8.0 * 3600.0, 1e-9);
  EXPECT_NEAR(nav.gyro.white_noise.x() / kDegPerRootHour_radprts, 0.002, 1e-15);
  EXPECT_NEAR(nav.gyro.bias_instability.x() / kDegPerHour_radps, 0.003, 1e-15);
  EXPECT_FALSE(nav.ideal);
  const ImuErrorSpec tac = imu_profile("tactical-grade");
  EXPECT_GT(tac.accel.white_noise.x(), 10.0 * nav.accel.white_noise.x());
  EXPECT_NEAR(tac.gyro.bias_instability.y() / kDegPerHour_radps, 1.0, 1e-12);
  const ImuErrorSpec id = imu_profile("ideal");
  EXPECT_TRUE(id.ideal);
  EXPECT_EQ(id.accel.white_noise, Eigen::Vector3d::Zero());
  EXPECT_EQ(id.gyro.bias, Eigen::Vector3d::Zero());
  try {
    (void)imu_profile("consumer");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("consumer"), std::string::npos);
  }
}

// ------------------------------------------------------------------- JSON

TEST(ImuErrorModel, JsonOverridesInFieldUnits) {
  const nlohmann::json j = nlohmann::json::parse(R"({
    "profile": "tactical-grade", "time_offset_s": 0.001,
    "accel": {"bias_ug": [10, -20, 30], "bias_instability_ug": 2, "vrw_ug_per_rthz": 5,
              "random_walk_ug_per_rts": 0.1, "scale_ppm": 7, "scale_negative_ppm": [1, 2, 3],
              "misalignment_arcsec": [1, 2, 3, 4, 5, 6], "bias_corr_time_s": 900,
              "bias_vs_temp": {"z": {"ref_c": 25, "coeffs_ug": [1.5, 0.02]},
                               "x": {"table_c": [0, 40], "table_ug": [-10, 10]}},
              "scale_vs_temp_ppm": {"y": {"coeffs_ppm": [0.5]}},
              "quantization_mps": 1e-5},
    "gyro": {"bias_deg_per_h": 0.01, "bias_instability_deg_per_h": 0.004,
             "arw_deg_per_rth": 0.003, "random_walk_deg_per_h_per_rth": 0.0001,
             "misalignment_arcsec": [[0, 1, 2], [3, 0, 4], [5, 6, 99]],
             "quantization_rad": 1e-7}})");
  JsonObject o(j, "scenario.imu");
  const ImuErrorSpec s = imu_error_spec_from_json(o);
  EXPECT_EQ(s.profile, "tactical-grade");
  EXPECT_DOUBLE_EQ(s.time_offset_s, 0.001);
  EXPECT_NEAR(s.accel.bias.y(), -20 * 9.80665e-6, 1e-18);
  EXPECT_NEAR(s.accel.bias_instability.x(), 2 * 9.80665e-6, 1e-18);
  EXPECT_NEAR(s.accel.white_noise.z(), 5 * 9.80665e-6, 1e-18);
  EXPECT_NEAR(s.accel.random_walk.y(), 0.1 * 9.80665e-6, 1e-18);
  EXPECT_EQ(s.accel.scale_ppm, Eigen::Vector3d::Constant(7.0));
  EXPECT_EQ(s.accel.scale_negative_ppm, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(s.accel.misalignment_rad(0, 1), 1 * kArcsec_rad, 1e-20);
  EXPECT_NEAR(s.accel.misalignment_rad(1, 0), 3 * kArcsec_rad, 1e-20);
  EXPECT_NEAR(s.accel.misalignment_rad(2, 1), 6 * kArcsec_rad, 1e-20);
  EXPECT_DOUBLE_EQ(s.accel.misalignment_rad(1, 1), 0.0);
  EXPECT_DOUBLE_EQ(s.accel.bias_corr_time_s, 900.0);
  EXPECT_NEAR(s.accel.bias_vs_temp[2].value(35.0), (1.5 * 10 + 0.02 * 100) * 9.80665e-6, 1e-18);
  EXPECT_NEAR(s.accel.bias_vs_temp[0].value(30.0), 5 * 9.80665e-6, 1e-18);
  EXPECT_TRUE(s.accel.bias_vs_temp[1].empty()) << "bias_vs_temp replaces the profile's model";
  EXPECT_NEAR(s.accel.scale_vs_temp_ppm[1].value(30.0), 5.0, 1e-12);  // default ref 20 °C
  EXPECT_DOUBLE_EQ(s.accel.quantization, 1e-5);
  EXPECT_NEAR(s.gyro.bias.z(), 0.01 * M_PI / 180 / 3600, 1e-20);
  EXPECT_NEAR(s.gyro.white_noise.x(), 0.003 * M_PI / 180 / 60, 1e-20);
  EXPECT_NEAR(s.gyro.random_walk.x(), 0.0001 * M_PI / 180 / 3600 / 60, 1e-22);
  EXPECT_NEAR(s.gyro.misalignment_rad(1, 2), 4 * kArcsec_rad, 1e-20);
  EXPECT_DOUBLE_EQ(s.gyro.misalignment_rad(2, 2), 0.0) << "diagonal ignored";
  EXPECT_DOUBLE_EQ(s.gyro.quantization, 1e-7);
  // Untouched keys keep the profile's values.
  EXPECT_EQ(s.gyro.scale_ppm, imu_profile("tactical-grade").gyro.scale_ppm);
  EXPECT_DOUBLE_EQ(s.gyro.bias_corr_time_s, imu_profile("tactical-grade").gyro.bias_corr_time_s);

  // Round trip: spec → JSON → spec.
  for (const ImuErrorSpec& spec : {s, imu_profile("navigation-grade"), imu_profile("tactical-grade"),
                                   imu_profile("ideal")}) {
    const nlohmann::json echo = to_json(spec);
    JsonObject oe(echo, "echo");
    expect_spec_near(imu_error_spec_from_json(oe), spec);
  }
  // Empty object: the default profile.
  const nlohmann::json empty = nlohmann::json::object();
  JsonObject oz(empty, "imu");
  expect_spec_near(imu_error_spec_from_json(oz), imu_profile("navigation-grade"));
}

TEST(ImuErrorModel, JsonStrictness) {
  auto has = [](const std::string& msg, const std::string& path) {
    return msg.find(path) != std::string::npos;
  };
  EXPECT_PRED2(has, json_error(R"({"profil": "ideal"})"), "scenario.imu.profil");
  EXPECT_PRED2(has, json_error(R"({"profile": "consumer"})"), "scenario.imu.profile");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_mg": 1}})"), "scenario.imu.accel.bias_mg");
  EXPECT_PRED2(has, json_error(R"({"gyro": {"arw_deg_per_rthz": 1}})"),
               "scenario.imu.gyro.arw_deg_per_rthz");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_ug": [1, 2]}})"), "scenario.imu.accel.bias_ug");
  EXPECT_PRED2(has, json_error(R"({"accel": {"vrw_ug_per_rthz": -1}})"),
               "scenario.imu.accel.vrw_ug_per_rthz");
  EXPECT_PRED2(has, json_error(R"({"accel": {"misalignment_arcsec": [1, 2, 3]}})"),
               "scenario.imu.accel.misalignment_arcsec");
  EXPECT_PRED2(has, json_error(R"({"accel": {"misalignment_arcsec": [[0,1,2],[3,0,"a"],[5,6,0]]}})"),
               "scenario.imu.accel.misalignment_arcsec[1][2]");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_vs_temp": {"z": {"coefs_ug": [1]}}}})"),
               "scenario.imu.accel.bias_vs_temp.z.coeffs_ug");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_vs_temp": {"z": {"coeffs_ug": [1], "x": 1}}}})"),
               "scenario.imu.accel.bias_vs_temp.z.x");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_vs_temp": {"w": {"coeffs_ug": [1]}}}})"),
               "scenario.imu.accel.bias_vs_temp.w");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_vs_temp": {"z": {"table_c": [0, 10], "table_ug": [1]}}}})"),
               "scenario.imu.accel.bias_vs_temp.z.table_ug");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_vs_temp": {"z": {"table_c": [10, 0], "table_ug": [1, 2]}}}})"),
               "scenario.imu.accel.bias_vs_temp.z.table_c");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_vs_temp": {"z": {"table_c": [0], "table_ug": [1], "ref_c": 3}}}})"),
               "scenario.imu.accel.bias_vs_temp.z.ref_c");
  EXPECT_PRED2(has, json_error(R"({"gyro": {"bias_vs_temp": {"x": {"coeffs_ug": [1]}}}})"),
               "scenario.imu.gyro.bias_vs_temp.x.coeffs_deg_per_h");
  EXPECT_PRED2(has, json_error(R"({"gyro": {"quantization_mps": 1}})"),
               "scenario.imu.gyro.quantization_mps");
  EXPECT_PRED2(has, json_error(R"({"accel": {"bias_corr_time_s": 0}})"),
               "scenario.imu.accel.bias_corr_time_s");
  EXPECT_PRED2(has, json_error(R"({"accel": 3})"), "scenario.imu.accel");
}

// ------------------------------------------------------- temperature profile

TEST(TemperatureProfile, WarmUpAndDrift) {
  TemperatureProfileSpec s;  // 15 → 35 °C, τ 5400 s, power on at −1800 s
  EXPECT_DOUBLE_EQ(sensor_temperature_c(s, -4000.0), 15.0);
  EXPECT_DOUBLE_EQ(sensor_temperature_c(s, -1800.0), 15.0);
  EXPECT_NEAR(sensor_temperature_c(s, -1800.0 + 5400.0), 15.0 + 20.0 * (1 - std::exp(-1.0)), 1e-12);
  EXPECT_NEAR(sensor_temperature_c(s, 1e6), 35.0, 1e-9);
  // Monotonic warm-up.
  double prev = -1e9;
  for (double t = -1800.0; t < 30000.0; t += 600.0) {
    const double temp = sensor_temperature_c(s, t);
    EXPECT_GT(temp, prev);
    prev = temp;
  }
  // Extra linear drift between start and end.
  s.drift_c_per_h = -2.0;
  s.drift_start_s = 3600.0;
  s.drift_end_s = 3.0 * 3600.0;
  TemperatureProfileSpec base;
  EXPECT_DOUBLE_EQ(sensor_temperature_c(s, 3000.0), sensor_temperature_c(base, 3000.0));
  EXPECT_NEAR(sensor_temperature_c(s, 2.0 * 3600.0), sensor_temperature_c(base, 7200.0) - 2.0, 1e-12);
  EXPECT_NEAR(sensor_temperature_c(s, 5.0 * 3600.0), sensor_temperature_c(base, 18000.0) - 4.0, 1e-12);
}

// The cabin table: linear between its points, held outside, added to the
// warm-up; its JSON round-trips and its errors name the key.
TEST(TemperatureProfile, CabinTable) {
  TemperatureProfileSpec s;
  const TemperatureProfileSpec base;
  s.cabin_t_s = {0.0, 1000.0, 3000.0};
  s.cabin_c = {5.0, -10.0, -6.0};
  EXPECT_NEAR(sensor_temperature_c(s, -500.0), sensor_temperature_c(base, -500.0) + 5.0, 1e-12);
  EXPECT_NEAR(sensor_temperature_c(s, 500.0), sensor_temperature_c(base, 500.0) - 2.5, 1e-12);
  EXPECT_NEAR(sensor_temperature_c(s, 2000.0), sensor_temperature_c(base, 2000.0) - 8.0, 1e-12);
  EXPECT_NEAR(sensor_temperature_c(s, 9000.0), sensor_temperature_c(base, 9000.0) - 6.0, 1e-12);
  const nlohmann::json echo = to_json(s);
  JsonObject oe(echo, "echo");
  const TemperatureProfileSpec back = temperature_profile_spec_from_json(oe);
  EXPECT_EQ(back.cabin_t_s, s.cabin_t_s);
  EXPECT_EQ(back.cabin_c, s.cabin_c);
  EXPECT_FALSE(to_json(base).contains("cabin_t_s"));
  auto err = [](const std::string& text) -> std::string {
    const nlohmann::json jj = nlohmann::json::parse(text);
    JsonObject oo(jj, "scenario.temperature");
    try {
      (void)temperature_profile_spec_from_json(oo);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(err(R"({"cabin_t_s": [0, 10], "cabin_c": [1]})").find("scenario.temperature.cabin_t_s"),
            std::string::npos);
  EXPECT_NE(err(R"({"cabin_t_s": [0, 0], "cabin_c": [1, 2]})").find("increase strictly"), std::string::npos);
}

TEST(TemperatureProfile, Json) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"ambient_c": -5, "operating_c": 40, "warmup_tau_s": 3600, "power_on_s": -600,
          "drift_c_per_h": 0.5, "drift_start_s": 100})");
  JsonObject o(j, "scenario.temperature");
  const TemperatureProfileSpec s = temperature_profile_spec_from_json(o);
  EXPECT_DOUBLE_EQ(s.ambient_c, -5.0);
  EXPECT_DOUBLE_EQ(s.warmup_tau_s, 3600.0);
  EXPECT_TRUE(std::isinf(s.drift_end_s));
  const nlohmann::json echo = to_json(s);
  EXPECT_FALSE(echo.contains("drift_end_s"));
  JsonObject oe(echo, "echo");
  EXPECT_EQ(to_json(temperature_profile_spec_from_json(oe)), echo);

  auto err = [](const std::string& text) -> std::string {
    const nlohmann::json jj = nlohmann::json::parse(text);
    JsonObject oo(jj, "scenario.temperature");
    try {
      (void)temperature_profile_spec_from_json(oo);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(err(R"({"ambient": 3})").find("scenario.temperature.ambient"), std::string::npos);
  EXPECT_NE(err(R"({"warmup_tau_s": 0})").find("scenario.temperature.warmup_tau_s"), std::string::npos);
  EXPECT_NE(err(R"({"drift_start_s": 10, "drift_end_s": 5})").find("scenario.temperature.drift_end_s"),
            std::string::npos);
}
