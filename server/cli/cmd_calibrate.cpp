// `strapgrav calibrate`: a calibration document from lab sessions.
//
// Inputs (--input, any number): an IMU file (imu.csv format, header with
// dvx_mps…), a pose log (poses.csv of simulate-lab: needed by --method lut),
// a lab description (lab.json: site gravity and latitude, IMU serial), or a
// directory holding imu.csv [poses.csv] [lab.json]. A pose log belongs to
// the IMU file of the same directory.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>

#include "engine/calibration/calibration.hpp"
#include "engine/calibration/deflection_estimate.hpp"
#include "engine/calibration/lookup_table.hpp"
#include "engine/calibration/lut_build.hpp"
#include "engine/calibration/pose_average.hpp"
#include "engine/calibration/pose_log.hpp"
#include "engine/calibration/static_detection.hpp"
#include "engine/calibration/thermal_fit.hpp"
#include "engine/core/units.hpp"
#include "engine/simulation/lab_scenario.hpp"
#include "engine/formats/series_io.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/progress_bar.hpp"

namespace strapgrav::cli {

namespace {

namespace fs = std::filesystem;

/// Bytes read to estimate the line length of a CSV file (progress bar).
constexpr std::size_t kProbeBytes = 1 << 16;
/// Temperature groups of different sessions are kept apart by this offset.
constexpr int kSessionTempOffset = 100000;
/// Length of the static chunks of the 1-D Z-bias approach, s.
constexpr double kZbiasChunk_s = 60.0;

/// The classified inputs.
struct Inputs {
  std::vector<std::string> imu;    ///< IMU files
  std::vector<std::string> poses;  ///< pose log of each IMU file ("" if none)
  std::optional<LabScenario> lab;  ///< the first lab description
  std::string lab_path;            ///< its file
};

std::string header_of(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::string line;
  std::getline(in, line);
  return line;
}

Inputs classify(const std::vector<std::string>& paths) {
  Inputs in;
  std::vector<std::string> poses_files, labs;
  for (const std::string& p : paths) {
    if (fs::is_directory(p)) {
      const fs::path d(p);
      if (!fs::exists(d / "imu.csv")) throw InputError(p + ": directory without imu.csv");
      in.imu.push_back((d / "imu.csv").string());
      if (fs::exists(d / "poses.csv")) poses_files.push_back((d / "poses.csv").string());
      if (fs::exists(d / "lab.json")) labs.push_back((d / "lab.json").string());
      continue;
    }
    if (!fs::exists(p)) throw InputError(p + ": no such file");
    if (fs::path(p).extension() == ".json") {
      labs.push_back(p);
      continue;
    }
    const std::string h = header_of(p);
    if (h.find("dvx_mps") != std::string::npos) {
      in.imu.push_back(p);
    } else if (h.find("t_start_s") != std::string::npos && h.find("roll_deg") != std::string::npos) {
      poses_files.push_back(p);
    } else {
      throw InputError(p + ": neither an IMU file (imu.csv header), a pose log (poses.csv) nor a lab description (.json)");
    }
  }
  if (in.imu.empty()) throw InputError("calibrate: no IMU file among the inputs");
  in.poses.assign(in.imu.size(), "");
  for (const std::string& pf : poses_files) {
    std::size_t match = in.imu.size();
    for (std::size_t i = 0; i < in.imu.size(); ++i)
      if (fs::path(in.imu[i]).parent_path() == fs::path(pf).parent_path()) match = i;
    if (match == in.imu.size() && in.imu.size() == 1 && poses_files.size() == 1) match = 0;
    if (match == in.imu.size()) throw InputError(pf + ": no IMU file in the same directory to pair it with");
    in.poses[match] = pf;
  }
  for (const std::string& l : labs) {
    LabScenario s = read_lab_scenario_file(l);
    if (!in.lab) {
      in.lab = s;
      in.lab_path = l;
    } else if (s.serial != in.lab->serial) {
      throw InputError(l + ": IMU serial \"" + s.serial + "\" differs from \"" + in.lab->serial + "\" in " + in.lab_path);
    }
  }
  return in;
}

/// Estimated number of lines of a file (from the first kProbeBytes).
double estimate_lines(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return 1.0;
  std::vector<char> buf(kProbeBytes);
  const std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
  std::fclose(f);
  const auto lines = static_cast<double>(std::count(buf.begin(), buf.begin() + static_cast<long>(n), '\n'));
  const auto size = static_cast<double>(fs::file_size(path));
  return lines > 0 ? size * lines / static_cast<double>(n) : 1.0;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void print_bsc(const BscResult& r) {
  const Eigen::VectorXd p = r.parameters, s = r.sigmas();
  std::cout << (r.asymmetric ? "BSSC" : "BSC") << ": " << r.intervals << " static intervals, " << r.distinct_poses
            << " distinct poses, " << r.iterations << " iterations, sigma0 " << std::setprecision(3) << r.sigma0
            << ", RMS residual " << r.rms_residual_mps2 / kMicroG_mps2 << " ug\n";
  std::cout << std::fixed;
  for (std::size_t i = 0; i < r.parameter_names.size(); ++i) {
    const std::string& n = r.parameter_names[i];
    const double f = n.rfind("bias", 0) == 0 ? 1.0 / kMicroG_mps2 : n.rfind("nonorth", 0) == 0 ? 1.0 / kArcsec_rad : 1e6;
    const char* unit = n.rfind("bias", 0) == 0 ? "ug" : n.rfind("nonorth", 0) == 0 ? "arcsec" : "ppm";
    const auto k = static_cast<Eigen::Index>(i);
    std::cout << "  " << std::setw(18) << std::left << n << std::right << std::setw(12) << std::setprecision(3)
              << p[k] * f << " +- " << std::setw(8) << s[k] * f << " " << unit << "\n";
  }
  if (r.gyro_estimated) {
    const Eigen::Vector3d b = r.gyro_bias_radps / kDegPerHour_radps, sg = r.gyro_bias_sigma_radps / kDegPerHour_radps;
    std::cout << std::setprecision(4) << "  gyro bias (deg/h)   " << b.x() << " " << b.y() << " " << b.z() << " +- "
              << sg.x() << " " << sg.y() << " " << sg.z() << (r.gyro_observable ? "  observable" : "  not observable")
              << (r.gyro_applied ? ", applied\n" : ", not applied\n");
  }
  std::cout.unsetf(std::ios::floatfield);
}

void print_thermal(const ThermalCalibration& t) {
  std::cout << std::setprecision(4);
  if (t.is_zbias()) {
    std::cout << "thermal zbias: " << t.zbias_samples << " static chunks, " << t.temp_min_c << " ... " << t.temp_max_c
              << " degC, degree " << t.degree << ", RMS residual " << t.zbias_rms_mps2 / kMicroG_mps2 << " ug\n";
  } else {
    std::cout << "thermal " << t.model << ": " << t.points.size() << " fits at " << t.groups.size() << " temperatures ("
              << t.temp_min_c << " ... " << t.temp_max_c << " degC), polynomial degree " << t.degree << "\n";
    const auto iz = 2;  // bias_z
    for (const ThermalGroup& g : t.groups)
      std::cout << "  " << std::setw(7) << g.temp_c << " degC  " << g.repetitions << " rep.  bias_z "
                << g.mean[iz] / kMicroG_mps2 << " ug (sd " << g.stddev[iz] / kMicroG_mps2 << ")  scale_z "
                << g.mean[5] * 1e6 << " ppm (sd " << g.stddev[5] * 1e6 << ")\n";
    std::cout << "  repeatability (pooled sd): bias_z " << t.repeatability[iz] / kMicroG_mps2 << " ug, scale_z "
              << t.repeatability[5] * 1e6 << " ppm\n";
  }
  for (const std::string& n : t.notes) std::cout << "  note: " << n << "\n";
}

void print_lut(const LookupTable& t) {
  std::cout << std::setprecision(4) << "lut " << to_string(t.space) << ": " << t.samples << " pose samples, "
            << t.temp_min_c << " ... " << t.temp_max_c << " degC\n";
  for (std::size_t i = 0; i < t.accel.size(); ++i) {
    std::cout << "  accel grid " << i << ":";
    for (const GridAxis& a : t.accel[i].axes()) std::cout << " " << a.name << "[" << a.count << "]";
    std::cout << "\n";
  }
  if (!t.gyro.empty()) std::cout << "  gyro grid: " << t.gyro[0].nodes() << " nodes\n";
  const DeflectionEstimate& d = t.deflection;
  if (d.estimated)
    std::cout << "  deflection of the vertical: xi " << d.xi_rad / kArcsec_rad << " +- " << d.sigma_xi_rad / kArcsec_rad
              << " arcsec, eta " << d.eta_rad / kArcsec_rad << " +- " << d.sigma_eta_rad / kArcsec_rad << " arcsec ("
              << d.level_poses << " level poses)\n";
  else
    std::cout << "  deflection of the vertical: assumed zero\n";
  std::cout << "  table - samples RMS (ug): " << t.fit_rms_mps2.x() / kMicroG_mps2 << " "
            << t.fit_rms_mps2.y() / kMicroG_mps2 << " " << t.fit_rms_mps2.z() / kMicroG_mps2 << "\n";
}

/// The command line of `calibrate`.
struct CalibrateOptions {
  std::string method, out, serial, model = "bssc", space = "TRP", gyro = "auto";
  std::vector<std::string> inputs;
  double gravity = kNaN, lat_deg = kNaN;
  int degree = 2, zbias_degree = 3;
  double block_s = 1.0, min_static_s = 10.0, guard_s = 1.0, pose_separation_deg = BscOptions{}.pose_separation_deg;
  double t_step = 2.0, r_step = 5.0, p_step = 6.0, s_step = 0.05;
  double t_smooth = LutOptions{}.t.smooth_sigma, r_smooth = 5.0, p_smooth = 3.0, s_smooth = 0.05;
  std::vector<double> t_range, r_range, p_range;
  bool lut_gyro = false, no_deflection = false, quiet = false;
};

/// Reads every IMU file once into its static detector; `samples` counts the IMU samples read.
std::vector<StaticIntervalDetector> detect_static(const Inputs& in, const CalibrateOptions& o, long& samples) {
  StaticDetectionOptions so;
  so.block_s = o.block_s;
  so.min_duration_s = o.min_static_s;
  std::vector<StaticIntervalDetector> dets;
  double total = 0.0, done = 0.0;
  for (const std::string& f : in.imu) total += estimate_lines(f);
  samples = 0;
  {
    ProgressBar bar("calibrate: reading", o.quiet);
    for (const std::string& f : in.imu) {
      dets.emplace_back(so);
      ImuCsvReader r(f);
      ImuSample s;
      long n = 0;
      while (r.next(s)) {
        dets.back().add(s);
        if ((++n & 0xffff) == 0) bar.update(std::min(0.99, (done + static_cast<double>(n)) / total));
      }
      dets.back().finish();
      done += static_cast<double>(n);
      samples += n;
    }
    bar.update(1.0);
  }
  return dets;
}

/// The `bsc` and `bssc` methods: one BSC/BSSC fit of all static intervals.
void calibrate_bsc(CalibrationDocument& doc, const CalibrateOptions& o, const std::vector<StaticAverage>& intervals,
                   BscOptions bo) {
  const auto gyro_decision = [&](bool observable) { return o.gyro == "yes" || (o.gyro == "auto" && observable); };
  bo.asymmetric = o.method == "bssc";
  BscResult r = fit_bsc(intervals, bo);
  r.gyro_applied = gyro_decision(r.gyro_observable);
  doc.temp_min_c = r.temp_min_c;
  doc.temp_max_c = r.temp_max_c;
  if (!o.quiet) print_bsc(r);
  doc.bsc = r;
}

/// The `thermal` method: BSC/BSSC per temperature with polynomials, or the 1-D Z bias.
void calibrate_thermal(CalibrationDocument& doc, const CalibrateOptions& o,
                       const std::vector<StaticIntervalDetector>& dets, const std::vector<StaticAverage>& intervals,
                       const BscOptions& bo) {
  const auto gyro_decision = [&](bool observable) { return o.gyro == "yes" || (o.gyro == "auto" && observable); };
  ThermalOptions to;
  to.bsc = bo;
  to.bsc.asymmetric = o.model == "bssc";
  to.degree = o.degree;
  to.zbias_degree = o.zbias_degree;
  ThermalCalibration t;
  if (o.model == "zbias") {
    std::vector<StaticAverage> chunks;
    for (const StaticIntervalDetector& d : dets)
      for (const StaticAverage& s : d.intervals(kZbiasChunk_s)) chunks.push_back(s);
    t = fit_thermal_zbias(chunks, to);
  } else {
    t = fit_thermal_bsc(intervals, to);
    t.gyro_applied = gyro_decision(t.gyro_applied);  // the fit sets it where some |b_g| > 3σ
  }
  doc.temp_min_c = t.temp_min_c;
  doc.temp_max_c = t.temp_max_c;
  if (!o.quiet) print_thermal(t);
  doc.thermal = t;
}

/// The `lut` method: look-up tables over the sample space from the pose holds.
void calibrate_lut(CalibrationDocument& doc, const CalibrateOptions& o, const Inputs& in,
                   const std::vector<StaticIntervalDetector>& dets, double gravity, double lat_deg) {
  LutOptions lo;
  lo.space = sample_space_from_string(o.space);
  lo.gravity_mps2 = gravity;
  lo.latitude_rad = lat_deg * kDeg_rad;
  lo.gyro = o.lut_gyro;
  lo.estimate_deflection = !o.no_deflection;
  lo.guard_s = o.guard_s;
  lo.t = {o.t_step, kNaN, kNaN, o.t_smooth};
  lo.r = {o.r_step * kDeg_rad, kNaN, kNaN, o.r_smooth * kDeg_rad};
  lo.p = {o.p_step * kDeg_rad, kNaN, kNaN, o.p_smooth * kDeg_rad};
  lo.s = {o.s_step * kG0_mps2, kNaN, kNaN, o.s_smooth * kG0_mps2};
  if (o.t_range.size() == 2) std::tie(lo.t.min, lo.t.max) = std::make_pair(o.t_range[0], o.t_range[1]);
  if (o.r_range.size() == 2) std::tie(lo.r.min, lo.r.max) = std::make_pair(o.r_range[0] * kDeg_rad, o.r_range[1] * kDeg_rad);
  if (o.p_range.size() == 2) std::tie(lo.p.min, lo.p.max) = std::make_pair(o.p_range[0] * kDeg_rad, o.p_range[1] * kDeg_rad);
  std::vector<PoseAverage> poses;
  for (std::size_t i = 0; i < in.imu.size(); ++i) {
    if (in.poses[i].empty())
      throw InputError("calibrate: --method lut needs the pose log (poses.csv) of " + in.imu[i]);
    std::vector<PoseAverage> p = average_holds(dets[i], read_lab_poses_csv(in.poses[i]), lo.guard_s);
    for (PoseAverage& x : p) x.hold.temp_index += static_cast<int>(i) * kSessionTempOffset;
    poses.insert(poses.end(), p.begin(), p.end());
  }
  LookupTable t = build_lut(poses, lo);
  doc.temp_min_c = t.temp_min_c;
  doc.temp_max_c = t.temp_max_c;
  if (!o.quiet) print_lut(t);
  doc.lut = std::move(t);
}

/// Runs `calibrate`: classify the inputs, detect the static intervals, fit, write the document.
int run_calibrate(const CalibrateOptions& o) {
  const auto t_begin = std::chrono::steady_clock::now();
  const Inputs in = classify(o.inputs);
  const double gravity = std::isfinite(o.gravity) ? o.gravity : in.lab ? in.lab->gravity_mps2() : kNaN;
  const double lat_deg = std::isfinite(o.lat_deg) ? o.lat_deg : in.lab ? in.lab->site.lat_deg : kNaN;
  const std::string serial = !o.serial.empty() ? o.serial : in.lab ? in.lab->serial : "";
  if (!std::isfinite(gravity))
    throw InputError("calibrate: the local scalar gravity is unknown: give --gravity-mps2 or a lab.json input");
  // Read every IMU file once into its static detector.
  long samples = 0;
  const std::vector<StaticIntervalDetector> dets = detect_static(in, o, samples);
  CalibrationDocument doc;
  doc.method = calibration_method_from_string(o.method);
  doc.imu_serial = serial;
  doc.created_utc = utc_now();
  doc.software = "strapgrav calibrate";
  nlohmann::json inputs = nlohmann::json::array();
  for (const std::string& p : o.inputs) inputs.push_back(p);
  doc.source = {{"inputs", inputs},
                {"imu_samples", samples},
                {"gravity_mps2", gravity},
                {"lat_deg", std::isfinite(lat_deg) ? nlohmann::json(lat_deg) : nlohmann::json(nullptr)},
                {"lab", in.lab ? nlohmann::json(in.lab->name) : nlohmann::json(nullptr)}};
  std::vector<StaticAverage> intervals;
  for (const StaticIntervalDetector& d : dets)
    for (const StaticAverage& s : d.intervals()) intervals.push_back(s);
  doc.source["static_intervals"] = intervals.size();
  BscOptions bo;
  bo.gravity_mps2 = gravity;
  bo.latitude_rad = lat_deg * kDeg_rad;
  bo.pose_separation_deg = o.pose_separation_deg;
  if (o.method == "bsc" || o.method == "bssc")
    calibrate_bsc(doc, o, intervals, bo);
  else if (o.method == "thermal")
    calibrate_thermal(doc, o, dets, intervals, bo);
  else
    calibrate_lut(doc, o, in, dets, gravity, lat_deg);
  write_calibration(doc, o.out);
  if (!o.quiet) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    std::cout << "calibration " << o.method << " of IMU \"" << serial << "\" (" << samples << " samples, "
              << intervals.size() << " static intervals) in " << std::setprecision(3) << el << " s -> " << o.out
              << "\n";
  }
  return 0;
}

}  // namespace

void add_calibrate(CLI::App& app, Registry& reg) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* c = app.add_subcommand("calibrate", "Calibrate an IMU from lab sessions: a versioned calibration document");
  c->add_option("--method", o->method, "bsc | bssc | thermal | lut")
      ->required()
      ->check(CLI::IsMember({"bsc", "bssc", "thermal", "lut"}));
  c->add_option("--input", o->inputs, "imu.csv, poses.csv, lab.json files or session directories")->required();
  c->add_option("--out", o->out, "calibration document to write (JSON)")->required();
  c->add_option("--serial", o->serial, "IMU serial number (default: from lab.json)");
  c->add_option("--gravity-mps2", o->gravity, "local scalar gravity, m/s^2 (default: from lab.json)");
  c->add_option("--lat-deg", o->lat_deg, "site latitude, deg (default: from lab.json; gyro biases)");
  c->add_option("--gyro", o->gyro, "apply the gyro biases: auto (when > 3 sigma) | yes | no (bsc, bssc, thermal)")
      ->check(CLI::IsMember({"auto", "yes", "no"}));
  c->add_option("--model", o->model, "thermal model: bsc | bssc | zbias (1-D Z bias)")
      ->check(CLI::IsMember({"bsc", "bssc", "zbias"}));
  c->add_option("--degree", o->degree, "thermal polynomial degree (default 2; zbias: --zbias-degree)");
  c->add_option("--zbias-degree", o->zbias_degree, "degree of the 1-D Z-bias polynomial (default 3)");
  c->add_option("--space", o->space, "lut sample space: T | TS | TRP | TPS | TRS (default TRP)")
      ->check(CLI::IsMember({"T", "TS", "TRP", "TPS", "TRS"}));
  c->add_option("--t-step-c", o->t_step, "lut temperature step, degC (default 2)");
  c->add_option("--roll-step-deg", o->r_step, "lut roll step (default 5)");
  c->add_option("--pitch-step-deg", o->p_step, "lut pitch step (default 6)");
  c->add_option("--s-step-g", o->s_step, "lut sensor-reading step, g (default 0.05)");
  c->add_option("--t-smooth-c", o->t_smooth, "lut Gaussian sigma in temperature, degC (default 6, a local-quadratic fit; 0: none)");
  c->add_option("--roll-smooth-deg", o->r_smooth, "lut Gaussian sigma in roll (default 5)");
  c->add_option("--pitch-smooth-deg", o->p_smooth, "lut Gaussian sigma in pitch (default 3)");
  c->add_option("--s-smooth-g", o->s_smooth, "lut Gaussian sigma in sensor reading, g (default 0.05)");
  c->add_option("--t-range-c", o->t_range, "lut temperature range MIN MAX (default: the samples)")->expected(2);
  c->add_option("--roll-range-deg", o->r_range, "lut roll range MIN MAX (default: the samples)")->expected(2);
  c->add_option("--pitch-range-deg", o->p_range, "lut pitch range MIN MAX (default: the samples)")->expected(2);
  c->add_flag("--lut-gyro", o->lut_gyro, "also tabulate the gyro errors (lut)");
  c->add_flag("--no-deflection", o->no_deflection, "lut: assume no deflection of the vertical (no level poses)");
  c->add_option("--guard-s", o->guard_s, "lut: seconds dropped at both ends of each hold (default 1)");
  c->add_option("--pose-separation-deg", o->pose_separation_deg,
                "bsc, bssc, thermal: static intervals whose gravity directions are closer than this are one pose "
                "(default 5; below half the pose spacing, e.g. 2 for the lut grid)")
      ->check(CLI::Range(0.01, 90.0));
  c->add_option("--block-s", o->block_s, "static detection block length, s (default 1)");
  c->add_option("--min-static-s", o->min_static_s, "shortest static interval kept, s (default 10)");
  c->add_flag("--quiet", o->quiet, "no progress bar or summary");
  reg.push_back({c, [o]() { return run_calibrate(*o); }});
}

}  // namespace strapgrav::cli
