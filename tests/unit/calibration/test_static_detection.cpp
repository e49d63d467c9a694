// Static-interval detection in raw lab data: one interval per hold, inside
// the hold, averaged whole; noise-free, noisy and tactical data; gaps;
// chunks; known windows; pose grouping.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/simulation/lab_scenario.hpp"
#include "engine/simulation/lab_simulation.hpp"
#include "engine/calibration/static_detection.hpp"

using namespace strapgrav;

namespace {

struct VectorSink final : LabSink {
  std::vector<ImuSample> v;
  void imu(const ImuSample& s) override { v.push_back(s); }
};

LabScenario lab(const std::string& profile) {
  LabScenario s;
  s.rate_hz = 50.0;
  s.oven.temperatures_c = {25.0};
  s.oven.settle_s = 30.0;
  s.poses.sets = {"26"};
  s.poses.hold_s = 20.0;
  s.imu = imu_profile(profile);
  return s;
}

/// Every interval lies inside one hold, and covers it but for ≤ 3 blocks.
void expect_one_per_hold(const std::vector<StaticAverage>& iv, const LabSimulation& sim, double block_s) {
  ASSERT_EQ(iv.size(), sim.holds().size());
  for (std::size_t i = 0; i < iv.size(); ++i) {
    const LabHold& h = sim.holds()[i];
    EXPECT_GE(iv[i].t_start_s, h.t_start_s - 1e-6) << h.pose.label;
    EXPECT_LE(iv[i].t_end_s, h.t_end_s + 1e-6) << h.pose.label;
    EXPECT_GT(iv[i].duration_s(), h.t_end_s - h.t_start_s - 3.0 * block_s - 1e-6) << h.pose.label;
  }
}

}  // namespace

TEST(StaticDetection, NoiseFreeDataAveragesExactly) {
  const LabSimulation sim(lab("ideal"));
  VectorSink sink;
  sim.run(sink);
  const auto iv = detect_static_intervals(sink.v);
  expect_one_per_hold(iv, sim, 1.0);
  for (std::size_t i = 0; i < iv.size(); ++i) {
    EXPECT_LT((iv[i].f_mps2 - sim.holds()[i].f_true_mps2).norm(), 1e-12);
    EXPECT_LT((iv[i].omega_radps - sim.holds()[i].w_true_radps).norm(), 1e-15);
    EXPECT_NEAR(iv[i].temp_mean_c, 25.0, 1e-12);
  }
}

TEST(StaticDetection, NavigationAndTacticalNoise) {
  for (const char* profile : {"navigation-grade", "tactical-grade"}) {
    LabScenario s = lab(profile);
    // White noise only, so that the mean is judged against its σ.
    for (TriadErrorSpec* t : {&s.imu.accel, &s.imu.gyro}) {
      t->bias.setZero();
      t->bias_instability.setZero();
      t->scale_ppm.setZero();
      t->scale_negative_ppm.setZero();
      t->misalignment_rad.setZero();
      for (auto& p : t->bias_vs_temp) p = TemperaturePoly{};
    }
    const LabSimulation sim(s);
    VectorSink sink;
    sim.run(sink);
    const auto iv = detect_static_intervals(sink.v);
    expect_one_per_hold(iv, sim, 1.0);
    if (iv.size() != sim.holds().size()) continue;
    for (std::size_t i = 0; i < iv.size(); ++i) {
      const Eigen::Vector3d z = (iv[i].f_mps2 - sim.holds()[i].f_true_mps2).cwiseQuotient(iv[i].f_sigma_mps2());
      EXPECT_LT(z.cwiseAbs().maxCoeff(), 4.5) << profile << " " << sim.holds()[i].pose.label;
      // σ of the mean from the pooled within-block scatter: N/√T.
      const double expect = s.imu.accel.white_noise.x() / std::sqrt(iv[i].duration_s());
      EXPECT_NEAR(iv[i].f_sigma_mps2().x() / expect, 1.0, 0.15) << profile;
    }
  }
}

TEST(StaticDetection, GapsSplitIntervals) {
  LabScenario s = lab("navigation-grade");
  s.poses.hold_s = 40.0;  // both halves stay longer than min_duration_s
  const LabSimulation sim(s);
  VectorSink sink;
  sim.run(sink);
  // Drop 2 s in the middle of the 5th pose hold.
  const LabHold& h = sim.holds()[5];
  const double mid = 0.5 * (h.t_start_s + h.t_end_s);
  std::vector<ImuSample> cut;
  for (const ImuSample& x : sink.v)
    if (x.time_s < mid - 1.0 || x.time_s > mid + 1.0) cut.push_back(x);
  const auto iv = detect_static_intervals(cut);
  ASSERT_EQ(iv.size(), sim.holds().size() + 1);
  EXPECT_LE(iv[5].t_end_s, mid - 1.0 + 1e-6);
  EXPECT_GE(iv[6].t_start_s, mid + 1.0 - 1e-6);
}

TEST(StaticDetection, ChunksAndWindows) {
  LabScenario s = lab("navigation-grade");
  s.poses.sets = {"faces"};
  s.poses.hold_s = 65.0;
  const LabSimulation sim(s);
  StaticIntervalDetector det;
  struct Feed final : LabSink {
    StaticIntervalDetector* d;
    void imu(const ImuSample& x) override { d->add(x); }
  } feed;
  feed.d = &det;
  sim.run(feed);
  det.finish();
  const auto whole = det.intervals();
  const auto chunks = det.intervals(10.0);
  ASSERT_EQ(whole.size(), 7u);  // settle + 6 faces
  // Each 63-s interval becomes 6 chunks (≤ 10 s, no short tail), which
  // recombine into the whole average.
  const StaticAverage& w = whole[3];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double dur = 0.0;
  int n = 0;
  for (const StaticAverage& c : chunks)
    if (c.t_start_s >= w.t_start_s - 1e-6 && c.t_end_s <= w.t_end_s + 1e-6) {
      EXPECT_LE(c.duration_s(), 15.0 + 1e-6);
      sum += c.f_mps2 * c.duration_s();
      dur += c.duration_s();
      ++n;
    }
  EXPECT_EQ(n, 6);
  EXPECT_NEAR(dur, w.duration_s(), 1e-6);
  EXPECT_LT((sum / dur - w.f_mps2).norm(), 1e-12);
  // A known window: whole blocks inside it.
  const LabHold& h = sim.holds()[3];
  const StaticAverage a = det.average_window(h.t_start_s + 1.0, h.t_end_s - 1.0);
  EXPECT_GE(a.t_start_s, h.t_start_s + 1.0 - 1e-6);
  EXPECT_LE(a.t_end_s, h.t_end_s - 1.0 + 1e-6);
  EXPECT_GT(a.duration_s(), h.t_end_s - h.t_start_s - 4.0);
  EXPECT_LT((a.f_mps2 - h.f_true_mps2).norm(), 1e-3);
  // Pose grouping: settle (z down) and the +z face are one pose.
  const std::vector<int> g = group_poses(whole, 5.0 * M_PI / 180.0);
  EXPECT_EQ(*std::max_element(g.begin(), g.end()), 5);
}
