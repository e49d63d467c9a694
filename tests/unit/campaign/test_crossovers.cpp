// Crossovers of survey lines and their adjustment (engine/campaign).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "engine/campaign/crossover_adjustment.hpp"
#include "engine/campaign/campaign_crossovers.hpp"
#include "engine/campaign/crossovers.hpp"
#include "engine/core/error.hpp"

using namespace strapgrav;

namespace {

/// A smooth synthetic field, mGal (the "truth" that every line samples).
double field_mgal(double lat_deg, double lon_deg) {
  return 20.0 * std::sin(lat_deg * 40.0) + 15.0 * std::cos(lon_deg * 25.0 + 0.3) +
         5.0 * std::sin((lat_deg + lon_deg) * 90.0);
}

/// A straight line from (lat0, lon0) to (lat1, lon1) sampled at n points,
/// starting at t0 with dt between samples.
SurveyLine straight(const std::string& flight, const std::string& id, double lat0, double lon0, double lat1,
                    double lon1, int n, double t0 = 0.0, double dt = 1.0) {
  SurveyLine l{flight, id, {}};
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / (n - 1);
    const double lat = lat0 + f * (lat1 - lat0), lon = lon0 + f * (lon1 - lon0);
    l.points.push_back({t0 + i * dt, lat, lon, 3000.0 + i, field_mgal(lat, lon), 0.5});
  }
  return l;
}

/// All pairs of segments, the brute-force reference for the grid search.
std::size_t brute_force_count(const std::vector<SurveyLine>& lines) {
  std::size_t n = 0;
  for (std::size_t a = 0; a < lines.size(); ++a)
    for (std::size_t b = a + 1; b < lines.size(); ++b)
      for (std::size_t i = 0; i + 1 < lines[a].points.size(); ++i)
        for (std::size_t j = 0; j + 1 < lines[b].points.size(); ++j) {
          const auto &p = lines[a].points[i], &p2 = lines[a].points[i + 1];
          const auto &q = lines[b].points[j], &q2 = lines[b].points[j + 1];
          const double rx = p2.lon_deg - p.lon_deg, ry = p2.lat_deg - p.lat_deg;
          const double sx = q2.lon_deg - q.lon_deg, sy = q2.lat_deg - q.lat_deg;
          const double den = rx * sy - ry * sx;
          if (den == 0.0) continue;
          const double qx = q.lon_deg - p.lon_deg, qy = q.lat_deg - p.lat_deg;
          const double t = (qx * sy - qy * sx) / den, u = (qx * ry - qy * rx) / den;
          if (t >= 0 && t < 1 && u >= 0 && u < 1) ++n;
        }
  return n;
}

}  // namespace

TEST(Crossovers, TwoStraightLinesCrossOnceWithInterpolatedValues) {
  const std::vector<SurveyLine> lines{straight("f1", "L1", 50.0, 10.0, 50.0, 10.5, 51, 0.0),
                                      straight("f1", "T1", 49.8, 10.2, 50.2, 10.2, 41, 1000.0)};
  const auto xs = find_crossovers(lines);
  ASSERT_EQ(xs.size(), 1u);
  const Crossover& x = xs[0];
  EXPECT_EQ(x.line_a, 0u);
  EXPECT_EQ(x.line_b, 1u);
  EXPECT_NEAR(x.lat_deg, 50.0, 1e-12);
  EXPECT_NEAR(x.lon_deg, 10.2, 1e-12);
  EXPECT_NEAR(x.a.time_s, 20.0, 1e-9);     // 0.2° of 0.5° along 50 samples
  EXPECT_NEAR(x.b.time_s, 1020.0, 1e-9);   // half way along 40 samples
  EXPECT_NEAR(x.a.h_m, 3020.0, 1e-9);
  EXPECT_NEAR(x.b.h_m, 3020.0, 1e-9);
  // Both lines sample one field: the difference is the interpolation error only.
  EXPECT_NEAR(x.diff_mgal(), 0.0, 0.05);
}

TEST(Crossovers, VertexOnVertexIsFoundOnce) {
  // Both lines have a sample exactly at the crossing (10.2, 50.0).
  const std::vector<SurveyLine> lines{straight("f1", "L1", 50.0, 10.0, 50.0, 10.4, 5),
                                      straight("f1", "T1", 49.9, 10.2, 50.1, 10.2, 3)};
  ASSERT_EQ(find_crossovers(lines).size(), 1u);
}

TEST(Crossovers, CollinearRepeatedLinesGiveNoCrossoverButTheirTiesDo) {
  const std::vector<SurveyLine> lines{straight("f1", "L1", 50.0, 10.0, 50.0, 10.4, 41),
                                      straight("f2", "L1", 50.0, 10.1, 50.0, 10.5, 41),  // re-flown, overlapping
                                      straight("f2", "T1", 49.9, 10.25, 50.1, 10.25, 21)};
  const auto xs = find_crossovers(lines);
  ASSERT_EQ(xs.size(), 2u);
  for (const Crossover& x : xs) EXPECT_EQ(x.line_b, 2u);
}

// A line re-flown on the same track wanders a few metres across it and
// crosses the first pass again and again at small angles: kept when asked
// for every intersection (x2sys's convention), skipped by the campaign's
// minimum crossing angle, which keeps the tie's crossovers.
TEST(Crossovers, ReflownLinesAtSmallAnglesAreSkippedByTheMinimumAngle) {
  SurveyLine wander = straight("f2", "L1", 50.0, 10.0, 50.0, 10.4, 401);
  for (std::size_t i = 0; i < wander.points.size(); ++i)
    wander.points[i].lat_deg += 3e-5 * std::sin(0.2 * static_cast<double>(i));  // ±3 m
  const std::vector<SurveyLine> lines{straight("f1", "L1", 50.0, 10.0, 50.0, 10.4, 401), wander,
                                      straight("f2", "T1", 49.9, 10.25, 50.1, 10.25, 21)};
  const auto all = find_crossovers(lines);
  std::size_t repeats = 0;
  for (const Crossover& x : all) repeats += x.line_b == 1u ? 1 : 0;
  EXPECT_GT(repeats, 10u);  // the wander crosses the straight pass every ~16 samples
  const auto kept = find_crossovers(lines, campaign_search_defaults());
  ASSERT_EQ(kept.size(), 2u);
  for (const Crossover& x : kept) EXPECT_EQ(x.line_b, 2u);
  CrossoverOptions none;
  none.min_angle_deg = 90.0;  // only a perfectly square crossing: the straight pass's with the tie
  EXPECT_LE(find_crossovers(lines, none).size(), 1u);
}

TEST(Crossovers, LineEndingOnAnotherIsACrossover) {
  const std::vector<SurveyLine> lines{straight("f1", "L1", 50.0, 10.0, 50.0, 10.4, 41),
                                      straight("f1", "T1", 49.9, 10.2, 50.0, 10.2, 11)};  // ends on L1
  const auto xs = find_crossovers(lines);
  ASSERT_EQ(xs.size(), 1u);
  EXPECT_NEAR(xs[0].b.time_s, 10.0, 1e-9);
}

TEST(Crossovers, PiecesOfOneLineDoNotCrossThemselves) {
  const std::vector<SurveyLine> lines{straight("f1", "L1", 50.0, 10.0, 50.0, 10.4, 41),
                                      straight("f1", "L1", 49.9, 10.2, 50.1, 10.2, 21)};
  EXPECT_TRUE(find_crossovers(lines).empty());
  CrossoverOptions o;
  o.same_line = true;
  EXPECT_EQ(find_crossovers(lines, o).size(), 1u);
}

TEST(Crossovers, GridSearchFindsWhatAllPairsFind) {
  // Wiggly lines in every direction, the grid index against all pairs.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SurveyLine> lines;
  for (int l = 0; l < 24; ++l) {
    SurveyLine s{"f" + std::to_string(l % 3), "L" + std::to_string(l), {}};
    double lat = 50.0 + 0.3 * u(rng), lon = 10.0 + 0.3 * u(rng);
    const double head = 3.14159 * u(rng);
    for (int i = 0; i < 200; ++i) {
      lat += 0.004 * std::cos(head) + 0.001 * u(rng);
      lon += 0.004 * std::sin(head) + 0.001 * u(rng);
      s.points.push_back({i * 1.0 + l * 1000.0, lat, lon, 3000.0, field_mgal(lat, lon), 0.5});
    }
    lines.push_back(s);
  }
  const auto xs = find_crossovers(lines);
  EXPECT_GT(xs.size(), 10u);
  EXPECT_EQ(xs.size(), brute_force_count(lines));
  for (const Crossover& x : xs) EXPECT_LT(x.line_a, x.line_b);
}

TEST(Crossovers, GapsSplitALineIntoPieces) {
  std::vector<ProductRow> rows;
  for (int i = 0; i < 30; ++i) {
    ProductRow r{};
    r.time_s = i < 15 ? i : i + 100;  // a 100-s gap
    r.lat_deg = 50.0;
    r.lon_deg = 10.0 + 0.001 * i;
    r.h_m = 3000.0;
    r.line = i < 5 ? "" : "L1";
    r.dg_mgal = {0.0, 0.0, 1.0};
    r.sdg_mgal = {1.0, 1.0, 0.5};
    rows.push_back(r);
  }
  const auto pieces = split_into_lines("f1", rows, 3.0);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0].points.size(), 10u);
  EXPECT_EQ(pieces[1].points.size(), 15u);
  EXPECT_EQ(pieces[1].line, "L1");
  EXPECT_EQ(pieces[1].flight, "f1");
}

namespace {

/// A survey: 10 E–W lines on flight "f1", 5 N–S ties on flight "f2", every
/// line with its own bias (and drift) and white noise on the product.
struct Survey {
  std::vector<SurveyLine> lines;
  std::vector<double> bias_mgal, drift_mgal_per_h;
};

Survey survey(double noise_mgal, bool drift, unsigned seed, double dt_s = 1.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Survey s;
  double t = 0.0;
  auto add = [&](SurveyLine l) {
    const double b = 3.0 * n01(rng), d = drift ? 2.0 * n01(rng) : 0.0;
    const double t_mid = 0.5 * (l.points.front().time_s + l.points.back().time_s);
    for (TrackPoint& p : l.points) p.dgd_mgal += b + d * (p.time_s - t_mid) / 3600.0 + noise_mgal * n01(rng);
    s.lines.push_back(l);
    s.bias_mgal.push_back(b);
    s.drift_mgal_per_h.push_back(d);
  };
  for (int i = 0; i < 10; ++i, t += 2000.0 * dt_s)
    add(straight("f1", "L" + std::to_string(101 + i), 50.0 + 0.02 * i, 10.0, 50.0 + 0.02 * i, 10.6, 601, t, dt_s));
  for (int i = 0; i < 5; ++i, t += 2000.0 * dt_s)
    add(straight("f2", "T" + std::to_string(1 + i), 49.99, 10.05 + 0.12 * i, 50.2, 10.05 + 0.12 * i, 301, t,
                 dt_s));
  return s;
}

/// The injected biases with their mean removed (the mean datum).
std::vector<double> demeaned(std::vector<double> b) {
  double m = 0.0;
  for (double x : b) m += x;
  m /= static_cast<double>(b.size());
  for (double& x : b) x -= m;
  return b;
}

}  // namespace

TEST(CrossoverAdjustment, RecoversInjectedLineBiases) {
  const double noise = 0.1;
  const Survey s = survey(noise, false, 11);
  const auto xs = find_crossovers(s.lines);
  ASSERT_EQ(xs.size(), 50u);
  const AdjustmentResult r = adjust_crossovers(s.lines, xs);
  ASSERT_EQ(r.units.size(), 15u);
  const std::vector<double> truth = demeaned(s.bias_mgal);
  double worst = 0.0;
  for (std::size_t k = 0; k < r.units.size(); ++k) {
    worst = std::max(worst, std::abs(r.units[k].bias_mgal - truth[k]));
    EXPECT_TRUE(r.units[k].connected);
    EXPECT_GT(r.units[k].sigma_mgal, 0.0);
  }
  EXPECT_LT(worst, 0.2);
  // After the adjustment the crossovers are at the noise of two products
  // (√2 × 0.3 mGal white noise, plus the interpolation of the field).
  EXPECT_GT(r.rms_before_mgal, 2.0);
  EXPECT_LT(r.rms_after_mgal, 1.3 * std::sqrt(2.0) * noise);
  EXPECT_EQ(r.used, 50u);
}

TEST(CrossoverAdjustment, BiasSigmaCoversTheErrorOverSeeds) {
  // σ of the corrections against their actual errors over 20 surveys.
  double chi2 = 0.0;
  int n = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Survey s = survey(0.5, false, 100 + seed);
    const auto xs = find_crossovers(s.lines);
    const AdjustmentResult r = adjust_crossovers(s.lines, xs);
    const std::vector<double> truth = demeaned(s.bias_mgal);
    for (std::size_t k = 0; k < r.units.size(); ++k, ++n) {
      const double e = (r.units[k].bias_mgal - truth[k]) / r.units[k].sigma_mgal;
      chi2 += e * e;
    }
  }
  const double ratio = std::sqrt(chi2 / n);  // 1 when σ is right
  EXPECT_GT(ratio, 0.7);
  EXPECT_LT(ratio, 1.4);
}

TEST(CrossoverAdjustment, DatumLineHoldsItsValue) {
  const Survey s = survey(0.1, false, 12);
  AdjustmentOptions o;
  o.datum = "f2/T3";
  const AdjustmentResult r = adjust_crossovers(s.lines, find_crossovers(s.lines), o);
  for (std::size_t k = 0; k < r.units.size(); ++k) {
    if (r.units[k].flight == "f2" && r.units[k].line == "T3") {
      EXPECT_EQ(r.units[k].bias_mgal, 0.0);
    } else {
      EXPECT_NEAR(r.units[k].bias_mgal, s.bias_mgal[k] - s.bias_mgal[12], 0.2);
    }
  }
  o.datum = "f9/L1";
  EXPECT_THROW((void)adjust_crossovers(s.lines, find_crossovers(s.lines), o), InputError);
}

TEST(CrossoverAdjustment, OutliersAreRejectedAndReported) {
  Survey s = survey(0.3, false, 13);
  // A spike of 15 mGal on line L103 where tie T2 crosses it.
  for (TrackPoint& p : s.lines[2].points)
    if (std::abs(p.lon_deg - 10.17) < 0.003) p.dgd_mgal += 15.0;
  const auto xs = find_crossovers(s.lines);
  const AdjustmentResult r = adjust_crossovers(s.lines, xs);
  std::size_t rejected = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!r.rejected[i]) continue;
    ++rejected;
    EXPECT_EQ(s.lines[xs[i].line_a].line, "L103");
    EXPECT_EQ(s.lines[xs[i].line_b].line, "T2");
  }
  EXPECT_EQ(rejected, 1u);
  const std::vector<double> truth = demeaned(s.bias_mgal);
  for (std::size_t k = 0; k < r.units.size(); ++k) EXPECT_NEAR(r.units[k].bias_mgal, truth[k], 0.25);
}

TEST(CrossoverAdjustment, BiasAndDriftPerFlight) {
  // Slow lines (10 s a sample: 100-min lines, 50-min ties) flown by two
  // flights, each with its own bias and drift.
  Survey s = survey(0.1, false, 14, 10.0);
  const double drift[2] = {3.0, -2.0}, bias[2] = {2.0, -1.0};
  double t_mid[2];
  for (int f = 0; f < 2; ++f) {
    double t0 = 1e30, t1 = -1e30;
    for (const SurveyLine& l : s.lines)
      if (l.flight == (f ? "f2" : "f1")) {
        t0 = std::min(t0, l.points.front().time_s);
        t1 = std::max(t1, l.points.back().time_s);
      }
    t_mid[f] = 0.5 * (t0 + t1);
  }
  for (std::size_t k = 0; k < s.lines.size(); ++k) {
    const int f = s.lines[k].flight == "f2" ? 1 : 0;
    for (TrackPoint& p : s.lines[k].points)
      p.dgd_mgal += -s.bias_mgal[k] + bias[f] + drift[f] * (p.time_s - t_mid[f]) / 3600.0;
  }
  AdjustmentOptions o;
  o.model = AdjustmentModel::kBiasDrift;
  o.unit = AdjustmentUnit::kFlight;
  o.drift_prior_mgal_per_h = 0.0;
  const AdjustmentResult r = adjust_crossovers(s.lines, find_crossovers(s.lines), o);
  ASSERT_EQ(r.units.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    ASSERT_TRUE(r.units[f].drift_estimated);
    EXPECT_NEAR(r.units[f].drift_mgal_per_h, drift[f], 0.05);
    EXPECT_NEAR(r.units[f].t_mid_s, t_mid[f], 1e-9);
  }
  EXPECT_NEAR(r.units[0].bias_mgal - r.units[1].bias_mgal, bias[0] - bias[1], 0.1);
  EXPECT_LT(r.rms_after_mgal, 1.3 * std::sqrt(2.0) * 0.1);
}

TEST(CrossoverAdjustment, DriftPerLineStaysBoundedWhereTheGridCannotSeeIt) {
  // Bias and drift per line on a grid: a common drift of the lines equals a
  // trend of the tie biases; the prior keeps it at zero, the fit is still
  // at the noise.
  const Survey s = survey(0.1, true, 17, 10.0);
  AdjustmentOptions o;
  o.model = AdjustmentModel::kBiasDrift;
  o.min_drift_span_s = 600.0;
  const AdjustmentResult r = adjust_crossovers(s.lines, find_crossovers(s.lines), o);
  for (const UnitCorrection& u : r.units) {
    EXPECT_TRUE(u.drift_estimated);
    EXPECT_LT(std::abs(u.drift_mgal_per_h), 8.0);
    EXPECT_TRUE(std::isfinite(u.sigma_drift_mgal_per_h));
  }
  EXPECT_LT(r.rms_after_mgal, 0.1 * r.rms_before_mgal);
}

TEST(CrossoverAdjustment, PerFlightBias) {
  Survey s = survey(0.2, false, 15);
  // Give each flight one bias: the lines' own biases removed, +4 on f1.
  for (std::size_t k = 0; k < s.lines.size(); ++k)
    for (TrackPoint& p : s.lines[k].points) p.dgd_mgal += -s.bias_mgal[k] + (s.lines[k].flight == "f1" ? 4.0 : 0.0);
  AdjustmentOptions o;
  o.unit = AdjustmentUnit::kFlight;
  const AdjustmentResult r = adjust_crossovers(s.lines, find_crossovers(s.lines), o);
  ASSERT_EQ(r.units.size(), 2u);
  EXPECT_NEAR(r.units[0].bias_mgal - r.units[1].bias_mgal, 4.0, 0.1);
  EXPECT_NEAR(r.units[0].bias_mgal + r.units[1].bias_mgal, 0.0, 1e-9);
}

TEST(CrossoverAdjustment, UnconnectedLinesGetNoCorrection) {
  Survey s = survey(0.2, false, 16);
  s.lines.push_back(straight("f3", "L900", 51.0, 11.0, 51.0, 11.2, 50, 1e5));
  const AdjustmentResult r = adjust_crossovers(s.lines, find_crossovers(s.lines));
  const UnitCorrection& u = r.units.back();
  EXPECT_FALSE(u.connected);
  EXPECT_EQ(u.bias_mgal, 0.0);
  EXPECT_TRUE(std::isnan(u.sigma_mgal));
}
