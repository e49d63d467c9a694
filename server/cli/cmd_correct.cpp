// `strapgrav correct`: applies a calibration document to an IMU file.
//
// Every sample is corrected at its own temperature; look-up tables over
// roll and pitch take the attitude from the specific force averaged over
// the last second (--attitude accel: static or unaccelerated data only;
// processing passes the navigation attitude instead) or assume a level
// IMU (--attitude level).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>

#include "engine/calibration/calibration.hpp"
#include "engine/formats/series_io.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

namespace {
/// Length of the running mean of the specific force for --attitude accel, s.
constexpr double kAttitudeWindow_s = 1.0;
/// Bytes read to estimate the line count of the input (progress bar).
constexpr std::size_t kProbeBytes = 1 << 16;

/// Estimated number of lines of a file from its first kProbeBytes.
double estimated_lines(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return 1.0;
  std::vector<char> buf(kProbeBytes);
  const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
  std::fseek(f, 0, SEEK_END);
  const long size = std::ftell(f);
  std::fclose(f);
  const auto lines = static_cast<double>(std::count(buf.begin(), buf.begin() + static_cast<long>(n), '\n'));
  return lines > 0 ? static_cast<double>(size) * lines / static_cast<double>(n) : 1.0;
}
}  // namespace

void add_correct(CLI::App& app, Registry& reg) {
  struct Opts {
    std::string calibration, imu, out, attitude = "accel";
    bool quiet = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* c = app.add_subcommand("correct", "Apply a calibration document to an IMU file (imu.csv format)");
  c->add_option("--calibration", o->calibration, "calibration document (strapgrav calibrate)")->required();
  c->add_option("--imu", o->imu, "IMU file to correct")->required();
  c->add_option("--out", o->out, "corrected IMU file to write")->required();
  c->add_option("--attitude", o->attitude,
                "roll/pitch for attitude-dependent tables: accel (from the specific force, 1-s mean) | level")
      ->check(CLI::IsMember({"accel", "level"}));
  c->add_flag("--quiet", o->quiet, "no progress bar or summary");
  reg.push_back({c, [o]() {
    const CalibrationDocument doc = read_calibration(o->calibration);
    ImuCsvReader r(o->imu);
    ImuSample first, second;
    if (!r.next(first)) throw InputError(o->imu + ": no samples");
    const bool has_second = r.next(second);
    const double dt0 = has_second ? second.time_s - first.time_s : 0.01;
    ImuCsvWriter w(o->out, r.has_temperature());
    ImuCorrector corr(doc, dt0);
    struct Recent {
      double t, dt;
      Eigen::Vector3d dv;
    };
    std::deque<Recent> window;
    Eigen::Vector3d sum_dv = Eigen::Vector3d::Zero();
    double sum_dt = 0.0, last_t = first.time_s - dt0;
    const double total = estimated_lines(o->imu);
    ProgressBar bar("correct", o->quiet);
    auto process = [&](ImuSample s) {
      double roll = 0.0, pitch = 0.0;
      if (o->attitude == "accel") {
        const double dt = s.time_s - last_t;
        last_t = s.time_s;
        window.push_back({s.time_s, dt, s.dv_mps});
        sum_dv += s.dv_mps;
        sum_dt += dt;
        while (window.size() > 1 && s.time_s - window.front().t >= kAttitudeWindow_s) {
          sum_dv -= window.front().dv;
          sum_dt -= window.front().dt;
          window.pop_front();
        }
        const auto rp = level_attitude(sum_dv / sum_dt);
        roll = rp[0];
        pitch = rp[1];
      }
      corr.correct(s, roll, pitch);
      w.write(s);
      if ((corr.samples() & 0xffff) == 0) bar.update(std::min(0.99, static_cast<double>(corr.samples()) / total));
    };
    process(first);
    if (has_second) {
      process(second);
      ImuSample s;
      while (r.next(s)) process(s);
    }
    w.close();
    bar.update(1.0);
    bar.done();
    if (!o->quiet) {
      std::cout << "corrected " << corr.samples() << " samples with the " << to_string(doc.method)
                << " calibration of IMU \"" << doc.imu_serial << "\" -> " << o->out << "\n";
      const std::pair<CorrectionFlag, const char*> flags[] = {
          {kCorrectionTemperatureClamped, "temperature outside the calibrated range (edge value used)"},
          {kCorrectionNoTemperature, "without temperature (middle of the range used)"},
          {kCorrectionAttitudeClamped, "roll/pitch outside the table (edge value used)"},
          {kCorrectionReadingClamped, "sensor reading outside the table (edge value used)"},
          {kCorrectionUncovered, "interpolated from table nodes without lab samples"}};
      for (const auto& [bit, text] : flags)
        if (corr.flagged(bit) > 0) std::cout << "  " << corr.flagged(bit) << " samples " << text << "\n";
    }
    return 0;
  }});
}

}  // namespace strapgrav::cli
