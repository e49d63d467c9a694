// Crossovers and their adjustment against GMT's x2sys (x2sys_cross,
// x2sys_list, x2sys_solve -Ec; Debian package gmt, installed by
// deploy/install-deps.sh): the reference implementation of crossover
// detection and per-track levelling (LESSONS.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <unistd.h>

#include "engine/campaign/crossover_adjustment.hpp"
#include "engine/campaign/crossovers.hpp"

using namespace strapgrav;
namespace fs = std::filesystem;

namespace {

/// Runs a shell command, returns its standard output; fails the test on a non-zero exit.
std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "cannot run: " << cmd;
    return out;
  }
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int rc = pclose(p);
  EXPECT_EQ(rc, 0) << cmd << "\n" << out;
  return out;
}

double field_mgal(double lat_deg, double lon_deg) {
  return 20.0 * std::sin(lat_deg * 40.0) + 15.0 * std::cos(lon_deg * 25.0 + 0.3) +
         5.0 * std::sin((lat_deg + lon_deg) * 90.0);
}

/// A survey of wavy lines and ties (turbulence-like wander of the track, so
/// that no crossing falls exactly on two samples), each line with a bias and
/// white noise.
std::vector<SurveyLine> wavy_survey(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<SurveyLine> lines;
  double t = 0.0;
  auto add = [&](const std::string& flight, const std::string& id, double lat0, double lon0, double dlat,
                 double dlon, int n) {
    SurveyLine l{flight, id, {}};
    const double bias = 3.0 * n01(rng), phase = 6.28 * n01(rng);
    for (int i = 0; i < n; ++i) {
      const double wander = 0.002 * std::sin(0.05 * i + phase);  // ≈ 200 m
      const double lat = lat0 + i * dlat + (dlon != 0.0 ? wander : 0.0);
      const double lon = lon0 + i * dlon + (dlat != 0.0 ? wander : 0.0);
      l.points.push_back({t + i, lat, lon, 3000.0, field_mgal(lat, lon) + bias + 0.2 * n01(rng), 0.3});
    }
    t += n + 300.0;
    lines.push_back(l);
  };
  // (ids built with append: GCC 12 warns falsely on "L" + std::to_string at -O2.)
  auto id = [](char kind, int n) { return std::string(1, kind).append(std::to_string(n)); };
  for (int i = 0; i < 8; ++i) add("f1", id('L', 101 + i), 50.0 + 0.025 * i, 10.0, 0.0, 0.0011, 500);
  for (int j = 0; j < 4; ++j) add("f2", id('T', 1 + j), 49.99, 10.04 + 0.14 * j, 0.0011, 0.0, 190);
  return lines;
}

struct X2sysCrossover {
  std::string a, b;
  double lon, lat, value;
};

}  // namespace

TEST(CrossoversX2sys, SameCrossoversAndAdjustmentAsGmt) {
  ASSERT_EQ(std::system("command -v gmt >/dev/null 2>&1"), 0)
      << "GMT is missing: deploy/install-deps.sh installs the Debian package gmt";
  const fs::path dir = fs::temp_directory_path() / ("strapgrav-x2sys-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "home");
  const std::vector<SurveyLine> lines = wavy_survey(5);

  // One track file per line (lon lat time dgd, full precision) and the
  // x2sys format definition of those columns.
  std::ofstream(dir / "sg.fmt") << "# strapgrav lines\n#ASCII\n#SKIP 0\n"
                                   "lon\ta\tN\t0\t1\t0\t%.10f\nlat\ta\tN\t0\t1\t0\t%.10f\n"
                                   "time\ta\tN\t0\t1\t0\t%.6f\ndgd\ta\tN\t0\t1\t0\t%.9f\n";
  std::map<std::string, std::size_t> index;
  {
    std::ofstream lis(dir / "tracks.lis");
    for (std::size_t l = 0; l < lines.size(); ++l) {
      const std::string name = lines[l].flight + "_" + lines[l].line;
      index[name] = l;
      lis << name << ".txt\n";
      std::ofstream f(dir / (name + ".txt"));
      f.precision(12);
      for (const TrackPoint& p : lines[l].points)
        f << p.lon_deg << ' ' << p.lat_deg << ' ' << p.time_s << ' ' << p.dgd_mgal << '\n';
    }
  }
  // -Il: linear interpolation along the track; -Qe: between tracks only;
  // -D: intersect in the lon/lat plane (no polar projection), as strapgrav does.
  const std::string env = "cd '" + dir.string() + "' && X2SYS_HOME='" + (dir / "home").string() + "' ";
  run(env + "gmt x2sys_init SG -Dsg.fmt -Etxt -Gd -F 2>&1");
  run(env + "gmt x2sys_cross =tracks.lis -TSG -Il -Qe -D > coe.txt");
  std::vector<X2sysCrossover> theirs;
  {
    std::ifstream in(dir / "coe.txt");
    std::string line, a, b;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream s(line);
      if (line[0] == '>') {
        std::string gt, za, zb;
        s >> gt >> a >> za >> b;
        continue;
      }
      std::vector<std::string> col;
      for (std::string c; s >> c;) col.push_back(c);
      ASSERT_GE(col.size(), 12u) << line;
      theirs.push_back({a, b, std::stod(col[0]), std::stod(col[1]), std::stod(col[10])});
    }
  }

  const std::vector<Crossover> ours = find_crossovers(lines);
  ASSERT_GT(ours.size(), 30u);
  EXPECT_EQ(ours.size(), theirs.size());
  // Each of theirs matches one of ours at the same place with the same value
  // (x2sys: track 1 − track 2, named in the segment header).
  double worst = 0.0;
  std::size_t matched = 0;
  for (const X2sysCrossover& x : theirs) {
    const std::size_t la = index.at(x.a), lb = index.at(x.b);
    for (const Crossover& c : ours) {
      if (!((c.line_a == la && c.line_b == lb) || (c.line_a == lb && c.line_b == la))) continue;
      if (std::abs(c.lon_deg - x.lon) > 1e-6 || std::abs(c.lat_deg - x.lat) > 1e-6) continue;
      const double v = c.line_a == la ? c.diff_mgal() : -c.diff_mgal();
      worst = std::max(worst, std::abs(v - x.value));
      ++matched;
      break;
    }
  }
  EXPECT_EQ(matched, theirs.size());
  EXPECT_LT(worst, 0.02) << "largest difference of a crossover value, mGal";

  // Levelling: x2sys_solve -Ec (a constant per track, unweighted, mean zero)
  // against the same model here, without robust rejection.
  run(env + "gmt x2sys_list coe.txt -TSG -Cdgd -Fnc > list.txt");
  std::istringstream solved(run(env + "gmt x2sys_solve list.txt -TSG -Cdgd -Ec"));
  std::map<std::size_t, double> correction;
  for (std::string name, col; solved >> name >> col;) {
    double v;
    solved >> v;
    correction[index.at(name)] = v;
  }
  ASSERT_EQ(correction.size(), lines.size());
  AdjustmentOptions o;
  o.weighted = false;
  o.reject_k = 0.0;
  const AdjustmentResult r = adjust_crossovers(lines, ours, o);
  std::vector<double> after;
  for (const Crossover& c : ours) after.push_back(c.diff_mgal() - (correction[c.line_a] - correction[c.line_b]));
  const double rms_gmt = rms_of(after);
  EXPECT_NEAR(r.rms_after_mgal, rms_gmt, 0.05 * rms_gmt);
  for (std::size_t l = 0; l < lines.size(); ++l)
    EXPECT_NEAR(r.units[r.unit_of_line[l]].bias_mgal, correction[l], 0.02) << lines[l].line;
  std::printf("[ measure ] x2sys: %zu crossovers (strapgrav %zu), largest value difference %.2e mGal; "
              "RMS before %.3f, after %.4f (x2sys_solve %.4f) mGal\n",
              theirs.size(), ours.size(), worst, r.rms_before_mgal, r.rms_after_mgal, rms_gmt);
  fs::remove_all(dir);
}
