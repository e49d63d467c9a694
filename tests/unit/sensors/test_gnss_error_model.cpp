// GNSS error model: statistics of the white and Gauss–Markov errors, the
// sigmas, the NED → geodetic conversion, outages, outliers, ideal fixes and
// strict JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "engine/earth/earth.hpp"
#include "engine/sensors/gnss_error_model.hpp"

using namespace strapgrav;

namespace {

GnssFix truth_fix(double t) {
  GnssFix f;
  f.time_s = t;
  f.lat_rad = 50.0 * M_PI / 180.0;
  f.lon_rad = 10.0 * M_PI / 180.0;
  f.h_m = 3000.0;
  f.vel_ned_mps = Eigen::Vector3d(90.0, 5.0, -1.0);
  return f;
}

std::string json_error(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  JsonObject o(j, "scenario.gnss");
  try {
    (void)gnss_error_spec_from_json(o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(GnssErrorModel, ErrorStatisticsAndSigmas) {
  // 200,000 fixes at 1 Hz: ≈ 670 correlation times of 300 s, so the
  // correlated part's variance is known to ≈ 5 %, the white part's to 0.3 %.
  const GnssErrorSpec s;
  GnssErrorGenerator g(s, 3);
  const int n = 200000;
  Eigen::Vector3d ss_pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d ss_vel = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const GnssFix t = truth_fix(1000.0 + i);
    const GnssFix m = g.apply(t);
    // The error recovered exactly through ECEF agrees with the NED error drawn.
    if (i % 1000 == 0) {
      const Eigen::Vector3d e = earth::ned_offset({t.lat_rad, t.lon_rad, t.h_m},
                                                  {m.lat_rad, m.lon_rad, m.h_m});
      ASSERT_LT((e - g.last_pos_error_ned_m()).norm(), 1e-6);
    }
    ss_pos += g.last_pos_error_ned_m().cwiseAbs2();
    ss_vel += (m.vel_ned_mps - t.vel_ned_mps).cwiseAbs2();
    if (i == 0) {
      const Eigen::Vector3d sig = (s.white_pos_m.cwiseAbs2() + s.corr_pos_m.cwiseAbs2()).cwiseSqrt();
      EXPECT_LT((m.sigma_pos_ned_m - sig).norm(), 1e-15);
      EXPECT_EQ(m.sigma_vel_ned_mps, s.white_vel_mps);
      EXPECT_EQ(m.time_s, t.time_s);
    }
  }
  const Eigen::Vector3d sig_pos = (s.white_pos_m.cwiseAbs2() + s.corr_pos_m.cwiseAbs2()).cwiseSqrt();
  for (int k = 0; k < 3; ++k) {
    const double rp = std::sqrt(ss_pos[k] / n) / sig_pos[k];
    const double rv = std::sqrt(ss_vel[k] / n) / s.white_vel_mps[k];
    EXPECT_NEAR(rp, 1.0, 0.06) << k;
    EXPECT_NEAR(rv, 1.0, 0.01) << k;
    std::cout << "[ measured ] axis " << k << ": RMS pos error / sigma = " << rp
              << ", RMS vel error / sigma = " << rv << "\n";
  }
}

TEST(GnssErrorModel, GaussMarkovCorrelation) {
  // Correlated part only, 1 Hz: autocorrelation at lag τ_c is e^{-1}, and the
  // process is exact for irregular spacing (every 2nd fix skipped below).
  GnssErrorSpec s;
  s.white_pos_m.setZero();
  s.white_vel_mps.setZero();
  s.corr_pos_m = Eigen::Vector3d(0.1, 0.2, 0.3);
  s.corr_time_s = 50.0;
  GnssErrorGenerator g(s, 8);
  std::vector<double> north;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    (void)g.apply(truth_fix(2.0 * i));  // 2 s spacing
    north.push_back(g.last_pos_error_ned_m().x());
  }
  double c0 = 0.0;
  double c25 = 0.0;  // lag 25 fixes = 50 s = τ_c
  for (int i = 0; i + 25 < n; ++i) {
    c0 += north[i] * north[i];
    c25 += north[i] * north[i + 25];
  }
  EXPECT_NEAR(std::sqrt(c0 / n), 0.1, 0.004);
  EXPECT_NEAR(c25 / c0, std::exp(-1.0), 0.02);
}

TEST(GnssErrorModel, OutagesAndIdeal) {
  GnssErrorSpec s;
  s.outages = {{100.0, 30.0}, {500.0, 0.5}};
  const GnssErrorGenerator g(s, 1);
  EXPECT_FALSE(g.in_outage(99.999));
  EXPECT_TRUE(g.in_outage(100.0));
  EXPECT_TRUE(g.in_outage(129.9));
  EXPECT_FALSE(g.in_outage(130.0));
  EXPECT_TRUE(g.in_outage(500.2));
  EXPECT_FALSE(g.in_outage(-1.0));

  GnssErrorSpec si;
  si.ideal = true;
  GnssErrorGenerator gi(si, 1);
  const GnssFix t = truth_fix(10.0);
  const GnssFix m = gi.apply(t);
  EXPECT_EQ(m.lat_rad, t.lat_rad);
  EXPECT_EQ(m.lon_rad, t.lon_rad);
  EXPECT_EQ(m.h_m, t.h_m);
  EXPECT_EQ(m.vel_ned_mps, t.vel_ned_mps);
  EXPECT_EQ(m.sigma_pos_ned_m, Eigen::Vector3d::Constant(kIdealGnssSigmaPos_m));
  EXPECT_EQ(m.sigma_vel_ned_mps, Eigen::Vector3d::Constant(kIdealGnssSigmaVel_mps));
  EXPECT_GT(kIdealGnssSigmaPos_m, 0.0);

  // A fix without velocity keeps it absent.
  GnssErrorGenerator g2(GnssErrorSpec{}, 2);
  GnssFix nv = truth_fix(0.0);
  nv.vel_ned_mps.setConstant(kNaN);
  const GnssFix mn = g2.apply(nv);
  EXPECT_FALSE(mn.has_velocity());
  EXPECT_TRUE(mn.sigma_vel_ned_mps.hasNaN());
  EXPECT_TRUE(mn.sigma_pos_ned_m.allFinite());
}

TEST(GnssErrorModel, OutliersAndDeterminism) {
  GnssErrorSpec s;
  s.outlier_prob = 0.1;
  s.outlier_m = 5.0;
  GnssErrorSpec clean = s;
  clean.outlier_prob = 0.0;
  GnssErrorGenerator a(s, 21);
  GnssErrorGenerator b(clean, 21);  // same streams: same noise, no outliers
  GnssErrorGenerator c(s, 21);
  int outliers = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const GnssFix ma = a.apply(truth_fix(i));
    (void)b.apply(truth_fix(i));
    const GnssFix mc = c.apply(truth_fix(i));
    ASSERT_EQ(ma.lat_rad, mc.lat_rad);
    const double jump = (a.last_pos_error_ned_m() - b.last_pos_error_ned_m()).norm();
    if (a.last_was_outlier()) {
      ++outliers;
      ASSERT_NEAR(jump, 5.0, 1e-12);
    } else {
      ASSERT_EQ(jump, 0.0);
    }
  }
  EXPECT_NEAR(static_cast<double>(outliers) / n, 0.1, 0.007);  // binomial 3σ ≈ 0.0064
  GnssErrorGenerator d(s, 22);
  EXPECT_NE(d.apply(truth_fix(0)).lat_rad, GnssErrorGenerator(s, 21).apply(truth_fix(0)).lat_rad);
}

TEST(GnssErrorModel, JsonOverridesRoundTripAndStrictness) {
  const nlohmann::json j = nlohmann::json::parse(R"({
      "rate_hz": 5, "white_pos_m": 0.02, "white_vel_mps": [0.01, 0.01, 0.02],
      "corr_pos_m": [0.03, 0.03, 0.05], "corr_time_s": 600,
      "outages": [{"start_s": 3600, "duration_s": 120}], "outlier_prob": 0.01, "outlier_m": 3})");
  JsonObject o(j, "scenario.gnss");
  const GnssErrorSpec s = gnss_error_spec_from_json(o);
  EXPECT_DOUBLE_EQ(s.rate_hz, 5.0);
  EXPECT_EQ(s.white_pos_m, Eigen::Vector3d::Constant(0.02));
  EXPECT_DOUBLE_EQ(s.white_vel_mps.z(), 0.02);
  EXPECT_DOUBLE_EQ(s.corr_time_s, 600.0);
  ASSERT_EQ(s.outages.size(), 1u);
  EXPECT_DOUBLE_EQ(s.outages[0].duration_s, 120.0);
  EXPECT_DOUBLE_EQ(s.outlier_m, 3.0);
  EXPECT_FALSE(s.ideal);
  const nlohmann::json echo = to_json(s);
  JsonObject oe(echo, "echo");
  EXPECT_EQ(to_json(gnss_error_spec_from_json(oe)), echo);
  const nlohmann::json def = to_json(GnssErrorSpec{});
  JsonObject od(def, "def");
  EXPECT_EQ(to_json(gnss_error_spec_from_json(od)), def);

  auto has = [](const std::string& msg, const std::string& path) {
    return msg.find(path) != std::string::npos;
  };
  EXPECT_PRED2(has, json_error(R"({"rate": 1})"), "scenario.gnss.rate");
  EXPECT_PRED2(has, json_error(R"({"rate_hz": 0})"), "scenario.gnss.rate_hz");
  EXPECT_PRED2(has, json_error(R"({"white_pos_m": [1, 2]})"), "scenario.gnss.white_pos_m");
  EXPECT_PRED2(has, json_error(R"({"corr_pos_m": -0.1})"), "scenario.gnss.corr_pos_m");
  EXPECT_PRED2(has, json_error(R"({"outages": [{"start_s": 1}]})"),
               "scenario.gnss.outages[0].duration_s");
  EXPECT_PRED2(has, json_error(R"({"outages": [{"start_s": 1, "duration_s": 0}]})"),
               "scenario.gnss.outages[0].duration_s");
  EXPECT_PRED2(has, json_error(R"({"outages": [{"start_s": 1, "duration_s": 5, "end_s": 6}]})"),
               "scenario.gnss.outages[0].end_s");
  EXPECT_PRED2(has, json_error(R"({"outlier_prob": 2})"), "scenario.gnss.outlier_prob");
}
