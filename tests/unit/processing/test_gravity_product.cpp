// The gravity product from smoothed epochs (build_products, hold_vertical_bias,
// the errors of closure), without a filter run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/core/time_interval.hpp"
#include "engine/core/units.hpp"
#include "engine/processing/gravity_product.hpp"

using namespace strapgrav;

// The vertical product is the measured sum δĝ_D − (C b̂)_D with the bias
// held at its pre-flight static value: any split of that sum between the
// bias and δg_D gives the same product.
TEST(Process, HeldVerticalBiasUndoesThePriorDrivenSplit) {
  std::vector<SmoothedEpoch> a, b;
  const std::vector<TimeInterval> statics{{0.0, 100.0}};
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()));
  for (int i = 0; i <= 400; ++i) {
    SmoothedEpoch x;
    x.nav.time_s = i;
    x.nav.q_nb = q;
    x.dg_mps2 = Eigen::Vector3d(0, 0, 1e-4 * std::sin(0.01 * i));
    x.accel_bias_mps2 = Eigen::Vector3d(2e-6, -1e-6, 3e-6);
    a.push_back(x);
    // The same measurements explained with a bias that changes after take-off.
    const double shift = i > 100 ? 2e-7 * (i - 100) : 0.0;
    x.accel_bias_mps2.z() += shift;
    x.dg_mps2.z() += (q * Eigen::Vector3d(0, 0, shift)).z();
    b.push_back(x);
  }
  const auto ha = hold_vertical_bias(a, statics);
  const auto hb = hold_vertical_bias(b, statics);
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(ha[i].dg_mps2.z(), a[i].dg_mps2.z(), 1e-15);  // constant bias: unchanged
    worst = std::max(worst, std::abs(hb[i].dg_mps2.z() - ha[i].dg_mps2.z()));
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_GT(std::abs(b.back().dg_mps2.z() - a.back().dg_mps2.z()), 5e-5);  // the split was there
}

// The held product's vertical σ adds the bias change since the pre-flight
// period under the filter's random-walk model: q·(t − t₀), or the Brownian
// bridge q·(t − t₀)(t₁ − t)/(t₁ − t₀) once the drift correction ties the
// bias to the post-flight period too.
TEST(Process, HeldVerticalBiasSigmaGrowsWithTheBiasRandomWalk) {
  const double t0 = 300.0, t1 = 3.0 * 3600.0 - 300.0;  // mid-times of the parks
  const std::vector<TimeInterval> statics{{0.0, 600.0}, {t1 - 300.0, t1 + 300.0}};
  std::vector<SmoothedEpoch> e;
  for (int i = 0; i <= 3 * 3600; ++i) {
    SmoothedEpoch x;
    x.nav.time_s = i;
    x.nav.lat_rad = 50.0 * M_PI / 180.0;
    x.nav.lon_rad = 10.0 * M_PI / 180.0;
    x.sdg_mps2 = Eigen::Vector3d::Constant(0.5 * kMgal_mps2);
    e.push_back(x);
  }
  ProcessingConfig c = default_processing_config();
  c.reference = {{50.0, 10.0, 0.0, 0.0}};
  c.imu.accel_bias_rw_mps2_per_rts = 1.0 * kMicroG_mps2 / 60.0;  // 1 µg/√h
  const double q_mgal2_per_s = std::pow(1.0 * kMicroG_mps2 / kMgal_mps2, 2) / 3600.0;
  auto sigma_d_at = [](const GravityProducts& p, double t) {
    for (const ProductRow& r : p.rows)
      if (std::abs(r.time_s - t) < 0.5) return r.sdg_mgal.z();
    return std::nan("");
  };
  const double tm = 0.5 * (t0 + t1);
  c.drift_correction = false;
  const GravityProducts walk = build_products(e, statics, c);
  EXPECT_NEAR(sigma_d_at(walk, tm), std::sqrt(0.25 + q_mgal2_per_s * (tm - t0)), 1e-3);
  c.drift_correction = true;
  const GravityProducts bridge = build_products(e, statics, c);
  ASSERT_TRUE(bridge.closure.valid) << bridge.closure.note;
  EXPECT_NEAR(sigma_d_at(bridge, tm), std::sqrt(0.25 + q_mgal2_per_s * (tm - t0) * (t1 - tm) / (t1 - t0)), 1e-3);
  EXPECT_NEAR(sigma_d_at(bridge, 1800.0), std::sqrt(0.25 + q_mgal2_per_s * 1500.0 * (t1 - 1800.0) / (t1 - t0)), 1e-3);
  c.hold_vertical_bias = false;  // the filter's own split: its σ as it is
  EXPECT_NEAR(sigma_d_at(build_products(e, statics, c), tm), 0.5, 1e-3);
}

// Without a reference gravity the error of closure at one parking position
// is still measured: the unknown reference cancels between the two periods.
TEST(Process, ClosureWithoutReferenceAtOneParkingPosition) {
  const std::vector<TimeInterval> statics{{0.0, 600.0}, {6600.0, 7200.0}};
  auto flight = [](double post_lat_deg) {
    std::vector<SmoothedEpoch> e;
    for (int i = 0; i <= 7200; ++i) {
      SmoothedEpoch x;
      x.nav.time_s = i;
      x.nav.lat_rad = (i >= 6600 ? post_lat_deg : 50.0) * M_PI / 180.0;
      x.nav.lon_rad = 10.0 * M_PI / 180.0;
      x.dg_mps2.z() = (i >= 6600 ? 13.0 : 10.0) * kMgal_mps2;  // 3 mGal of drift
      x.sdg_mps2 = Eigen::Vector3d::Constant(0.5 * kMgal_mps2);
      e.push_back(x);
    }
    return e;
  };
  ProcessingConfig c = default_processing_config();
  c.reference = {{50.0, 10.0, 0.0, 4.0}};
  const Closure with = build_products(flight(50.0), statics, c).closure;
  ASSERT_TRUE(with.valid) << with.note;
  EXPECT_FALSE(with.relative);
  EXPECT_NEAR(with.pre.dgd_mgal, 6.0, 1e-9);
  EXPECT_NEAR(with.closure_mgal, 3.0, 1e-9);
  c.reference.clear();
  const Closure without = build_products(flight(50.0), statics, c).closure;
  ASSERT_TRUE(without.valid) << without.note;
  EXPECT_TRUE(without.relative);
  EXPECT_TRUE(std::isnan(without.pre.dgd_mgal));
  EXPECT_NEAR(without.closure_mgal, with.closure_mgal, 1e-9);
  EXPECT_NEAR(without.drift_mgal_per_h, 3.0 / without.duration_h, 1e-9);
  EXPECT_EQ(to_json(without)["relative"], true);
  EXPECT_EQ(to_json(without)["pre"]["dgd_mgal"], nullptr);
  // Landing at another airfield (5.6 km away): nothing to compare with.
  const Closure elsewhere = build_products(flight(50.05), statics, c).closure;
  EXPECT_FALSE(elsewhere.valid);
  EXPECT_NE(elsewhere.note.find("no reference gravity"), std::string::npos) << elsewhere.note;
}
