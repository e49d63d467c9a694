#include "engine/analysis/bias_change_study.hpp"
#include "engine/core/units.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "engine/earth/earth.hpp"
#include "engine/processing/flight_data.hpp"
#include "engine/formats/json_reader.hpp"
#include "engine/math/lowpass.hpp"
#include "engine/processing/process.hpp"
#include "engine/simulation/simulator.hpp"

namespace strapgrav {

namespace {

/// Product times are matched to this resolution, s.
constexpr double kTimeMatch_s = 1e-3;
/// Largest accepted |amplitude|, mGal (a guard against a unit mistake).
constexpr double kMaxAmplitude_mgal = 1e4;
/// Smallest mean squared variation of the injected change on a line, mGal².
constexpr double kMinVariation_mgal2 = 1e-12;

/// SVG geometry, pixels.
constexpr double kSvgWidth = 860.0;
constexpr double kPanelHeight = 300.0;
constexpr double kMarginLeft = 70.0;
constexpr double kMarginRight = 180.0;
constexpr double kMarginTop = 40.0;
constexpr double kMarginBottom = 50.0;
/// Ticks per axis aimed at.
constexpr int kTicks = 6;

/// The change's time profile, 0 … 1, at time t (GPS s).
double profile(BiasChangeKind kind, double start, double end, double t) {
  if (t < start) return 0.0;
  if (kind == BiasChangeKind::kStep || t >= end) return 1.0;
  return (t - start) / (end - start);
}

/// Value of a (t, x) series at time t by linear interpolation.
double interpolate(const std::vector<double>& t, const std::vector<double>& x, double at) {
  const auto it = std::lower_bound(t.begin(), t.end(), at);
  if (it == t.begin()) return x.front();
  if (it == t.end()) return x.back();
  const auto i = static_cast<std::size_t>(it - t.begin());
  const double w = (at - t[i - 1]) / (t[i] - t[i - 1]);
  return (1.0 - w) * x[i - 1] + w * x[i];
}

/// The series x(t) as the product sees it at t_out: low-passed with the
/// product filter, or interpolated for a raw product.
std::vector<double> as_product(const std::vector<double>& t, const std::vector<double>& x,
                               const ProcessingConfig& pc, const std::vector<double>& t_out) {
  if (!pc.raw) return gaussian_lowpass_times(t, x, pc.filter_length_s, t_out);
  std::vector<double> y;
  y.reserve(t_out.size());
  for (double to : t_out) y.push_back(interpolate(t, x, to));
  return y;
}

long long time_key(double t) { return std::llround(t / kTimeMatch_s); }

/// One case from the baseline and the injected run.
BiasChangeCase evaluate_case(const ProcessResult& base, const ProcessResult& run,
                             const BiasChangeStudyConfig& config, const ProcessingConfig& pc,
                             BiasChangeCase c) {
  // The product difference on the line.
  std::map<long long, double> run_dgd;
  for (const ProductRow& r : run.products.rows) run_dgd[time_key(r.time_s)] = r.dg_mgal.z();
  std::vector<double> t_out, in_gravity;
  for (const ProductRow& r : base.products.rows) {
    if (r.time_s < c.line_start_s || r.time_s > c.line_end_s || !std::isfinite(r.dg_mgal.z())) continue;
    const auto it = run_dgd.find(time_key(r.time_s));
    if (it == run_dgd.end() || !std::isfinite(it->second)) continue;
    t_out.push_back(r.time_s);
    in_gravity.push_back(-(it->second - r.dg_mgal.z()));
  }
  if (t_out.empty())
    throw InputError("bias-change study: line " + c.line + " has no product epochs");

  // The bias-estimate difference and the injected change, projected down.
  if (base.epochs.size() != run.epochs.size())
    throw std::logic_error("bias-change study: the runs have different smoothed epochs");
  std::vector<double> t_ep, bias_d, injected_d;
  t_ep.reserve(run.epochs.size());
  bias_d.reserve(run.epochs.size());
  injected_d.reserve(run.epochs.size());
  for (std::size_t k = 0; k < run.epochs.size(); ++k) {
    const SmoothedEpoch& e = run.epochs[k];
    if (std::abs(e.nav.time_s - base.epochs[k].nav.time_s) > kTimeMatch_s)
      throw std::logic_error("bias-change study: the runs' smoothed epochs differ in time");
    const Eigen::Vector3d d_b = e.accel_bias_mps2 - base.epochs[k].accel_bias_mps2;
    const Eigen::Vector3d axis_n = e.nav.q_nb * config.axis_b.normalized();
    t_ep.push_back(e.nav.time_s);
    bias_d.push_back((e.nav.q_nb * d_b).z() / kMgal_mps2);
    injected_d.push_back(axis_n.z() * config.amplitude_mgal *
                         profile(c.kind, c.change_start_s, c.change_end_s, e.nav.time_s));
  }
  std::vector<double> in_bias = as_product(t_ep, bias_d, pc, t_out);
  std::vector<double> injected = as_product(t_ep, injected_d, pc, t_out);

  // Least-squares gains with an intercept: y = offset + fraction·Ã_D.
  double n = 0.0, mx = 0.0, mg = 0.0, mb = 0.0;
  for (std::size_t i = 0; i < t_out.size(); ++i) {
    if (!std::isfinite(injected[i]) || !std::isfinite(in_bias[i])) continue;
    n += 1.0;
    mx += injected[i];
    mg += in_gravity[i];
    mb += in_bias[i];
  }
  if (n < 2.0) throw InputError("bias-change study: line " + c.line + " is too short to evaluate");
  mx /= n;
  mg /= n;
  mb /= n;
  double sxx = 0.0, sgx = 0.0, sbx = 0.0;
  for (std::size_t i = 0; i < t_out.size(); ++i) {
    if (!std::isfinite(injected[i]) || !std::isfinite(in_bias[i])) continue;
    const double dx = injected[i] - mx;
    sxx += dx * dx;
    sgx += (in_gravity[i] - mg) * dx;
    sbx += (in_bias[i] - mb) * dx;
  }
  if (!(sxx > kMinVariation_mgal2 * n))
    throw InputError("bias-change study: the change on line " + c.line +
                     " does not vary on the line's product epochs (horizontal axis, or a line "
                     "shorter than the product filter?)");
  c.gravity_fraction = sgx / sxx;
  c.bias_fraction = sbx / sxx;
  c.gravity_offset_mgal = mg - c.gravity_fraction * mx;
  c.bias_offset_mgal = mb - c.bias_fraction * mx;
  c.final_in_gravity_mgal = in_gravity.back();
  c.final_in_bias_mgal = in_bias.back();
  c.series = {std::move(t_out), std::move(injected), std::move(in_gravity), std::move(in_bias)};
  return c;
}

double mean_fraction(const std::vector<BiasChangeCase>& cases, BiasChangeKind kind) {
  double s = 0.0;
  int n = 0;
  for (const BiasChangeCase& c : cases)
    if (c.kind == kind) {
      s += c.gravity_fraction;
      ++n;
    }
  return n > 0 ? s / n : std::numeric_limits<double>::quiet_NaN();
}

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// A "nice" tick step (1, 2 or 5 × 10^k) for a range.
double tick_step(double range) {
  const double raw = range / kTicks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

}  // namespace

std::string_view bias_change_kind_name(BiasChangeKind k) {
  return k == BiasChangeKind::kStep ? "step" : "ramp";
}

BiasChangeKind parse_bias_change_kind(std::string_view text) {
  std::string t(text);
  for (char& ch : t) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (t == "step") return BiasChangeKind::kStep;
  if (t == "ramp") return BiasChangeKind::kRamp;
  throw std::invalid_argument("bias change '" + std::string(text) + "': expected step or ramp");
}

void BiasChangeStudyConfig::validate() const {
  if (!std::isfinite(amplitude_mgal) || amplitude_mgal == 0.0 ||
      std::abs(amplitude_mgal) > kMaxAmplitude_mgal)
    throw std::invalid_argument("bias-change study: amplitude_mgal must be finite, non-zero and "
                                "at most 1e4 in magnitude");
  if (!axis_b.allFinite() || axis_b.norm() == 0.0)
    throw std::invalid_argument("bias-change study: axis_b must be a finite non-zero vector");
  if (kinds.empty()) throw std::invalid_argument("bias-change study: no kind of change selected");
}

BiasChangeStudyResult run_bias_change_study(const Scenario& scenario,
                                            const BiasChangeStudyConfig& config,
                                            const ProcessingConfig* processing,
                                            const StudyProgress& progress) {
  config.validate();
  const Simulation sim(scenario);
  const ProcessingConfig pc =
      processing ? *processing : processing_config_from_json(processing_config_for(sim));
  const double t0 = sim.scenario().start_gps_s;

  // The lines to inject on.
  std::vector<FlownLine> lines;
  for (const FlownLine& l : sim.path().lines)
    if (config.lines.empty() ||
        std::find(config.lines.begin(), config.lines.end(), l.id) != config.lines.end())
      lines.push_back(l);
  for (const std::string& id : config.lines)
    if (std::none_of(lines.begin(), lines.end(), [&](const FlownLine& l) { return l.id == id; })) {
      std::string known;
      for (const FlownLine& l : sim.path().lines) known += (known.empty() ? "" : ", ") + l.id;
      throw InputError("bias-change study: line '" + id + "' is not flown (lines: " + known + ")");
    }
  if (lines.empty()) throw InputError("bias-change study: the scenario flies no line");

  const double runs = 1.0 + static_cast<double>(lines.size() * config.kinds.size());
  double done = 0.0;
  const auto step_progress = [&](double f) {
    if (progress) progress((done + f) / (runs + 1.0));
  };

  SimulatedRecordings rec = simulate_to_memory(sim);
  FlightData data;
  data.imu = std::move(rec.imu);
  data.imu_dt_s = 1.0 / sim.scenario().imu_rate_hz;
  for (GnssFix& f : rec.gnss)
    if (f.time_s >= data.imu.front().time_s && f.time_s <= data.imu.back().time_s)
      data.gnss.push_back(f);
  data.has_temperature = std::any_of(data.imu.begin(), data.imu.end(),
                                     [](const ImuSample& s) { return std::isfinite(s.temp_c); });
  done = 1.0;
  step_progress(0.0);

  const auto processing_progress = [&](const std::string&, double f) { step_progress(f); };
  const ProcessResult base = process_flight(data, pc, {}, processing_progress);
  done += 1.0;

  BiasChangeStudyResult result;
  result.scenario_name = sim.scenario().name;
  result.config = config;
  result.filter_length_s = pc.raw ? 0.0 : pc.filter_length_s;
  const Eigen::Vector3d axis = config.axis_b.normalized();
  const double amplitude = config.amplitude_mgal * kMgal_mps2;
  const double half_dt = 0.5 * data.imu_dt_s;
  for (const FlownLine& l : lines)
    for (BiasChangeKind kind : config.kinds) {
      BiasChangeCase c;
      c.line = l.id;
      c.kind = kind;
      c.line_start_s = t0 + l.t_start_s;
      c.line_end_s = t0 + l.t_end_s;
      c.change_start_s = kind == BiasChangeKind::kStep ? 0.5 * (c.line_start_s + c.line_end_s)
                                                       : c.line_start_s;
      c.change_end_s = kind == BiasChangeKind::kStep ? c.change_start_s : c.line_end_s;
      const double dt = data.imu_dt_s;
      const double start = c.change_start_s;
      const double end = c.change_end_s;
      const ImuCorrection inject = [&axis, amplitude, dt, half_dt, kind, start, end](
                                       ImuSample& s, double, double) {
        const double p = profile(kind, start, end, s.time_s - half_dt);
        if (p != 0.0) s.dv_mps += axis * (amplitude * p * dt);
      };
      const ProcessResult run = process_flight(data, pc, inject, processing_progress);
      result.cases.push_back(evaluate_case(base, run, config, pc, std::move(c)));
      done += 1.0;
    }
  result.mean_step_gravity_fraction = mean_fraction(result.cases, BiasChangeKind::kStep);
  result.mean_ramp_gravity_fraction = mean_fraction(result.cases, BiasChangeKind::kRamp);
  if (progress) progress(1.0);
  return result;
}

nlohmann::json to_json(const BiasChangeStudyResult& r) {
  nlohmann::json cases = nlohmann::json::array();
  for (const BiasChangeCase& c : r.cases)
    cases.push_back({{"line", c.line},
                     {"kind", std::string(bias_change_kind_name(c.kind))},
                     {"line_start_s", c.line_start_s},
                     {"line_end_s", c.line_end_s},
                     {"change_start_s", c.change_start_s},
                     {"change_end_s", c.change_end_s},
                     {"gravity_fraction", c.gravity_fraction},
                     {"bias_fraction", c.bias_fraction},
                     {"gravity_offset_mgal", c.gravity_offset_mgal},
                     {"bias_offset_mgal", c.bias_offset_mgal},
                     {"final_in_gravity_mgal", c.final_in_gravity_mgal},
                     {"final_in_bias_mgal", c.final_in_bias_mgal},
                     {"series",
                      {{"time_s", c.series.time_s},
                       {"injected_mgal", c.series.injected},
                       {"in_gravity_mgal", c.series.in_gravity},
                       {"in_bias_mgal", c.series.in_bias}}}});
  const auto number_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  const Eigen::Vector3d& a = r.config.axis_b;
  return {{"scenario", r.scenario_name},
          {"amplitude_mgal", r.config.amplitude_mgal},
          {"axis_b", {a.x(), a.y(), a.z()}},
          {"filter_length_s", r.filter_length_s},
          {"mean_step_gravity_fraction", number_or_null(r.mean_step_gravity_fraction)},
          {"mean_ramp_gravity_fraction", number_or_null(r.mean_ramp_gravity_fraction)},
          {"cases", cases}};
}

std::string bias_change_markdown(const BiasChangeStudyResult& r) {
  std::ostringstream out;
  out << "Accelerometer bias changes of " << r.config.amplitude_mgal
      << " mGal (body axis " << r.config.axis_b.normalized().transpose()
      << ") injected on the lines of '" << r.scenario_name << "', product filter L = "
      << r.filter_length_s << " s. Fractions of the (low-passed, down-projected) change that "
         "appear in the gravity product and in the bias estimate (least-squares gains over "
         "the line's product epochs); the levels are the fits' constants on the line (the "
         "smoother's spreading of a lasting change and the tie to the reference).\n\n";
  out << "| line | change | in gravity | in bias estimate | sum | level in gravity (mGal) | "
         "level in bias (mGal) |\n";
  out << "|---|---|---|---|---|---|---|\n";
  for (const BiasChangeCase& c : r.cases)
    out << "| " << c.line << " | " << bias_change_kind_name(c.kind) << " | "
        << fixed(c.gravity_fraction, 3) << " | " << fixed(c.bias_fraction, 3) << " | "
        << fixed(c.gravity_fraction + c.bias_fraction, 3) << " | "
        << fixed(c.gravity_offset_mgal, 3) << " | " << fixed(c.bias_offset_mgal, 3) << " |\n";
  out << "\nMean share in the gravity product: steps "
      << (std::isfinite(r.mean_step_gravity_fraction) ? fixed(r.mean_step_gravity_fraction, 3) : "-")
      << ", ramps "
      << (std::isfinite(r.mean_ramp_gravity_fraction) ? fixed(r.mean_ramp_gravity_fraction, 3) : "-")
      << ".\n";
  return out.str();
}

std::string bias_change_svg(const BiasChangeStudyResult& r) {
  std::vector<const BiasChangeCase*> panels;
  for (BiasChangeKind kind : r.config.kinds)
    for (const BiasChangeCase& c : r.cases)
      if (c.kind == kind) {
        panels.push_back(&c);
        break;
      }
  const double height = kPanelHeight * static_cast<double>(std::max<std::size_t>(panels.size(), 1));
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kSvgWidth << "\" height=\""
      << height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const double plot_w = kSvgWidth - kMarginLeft - kMarginRight;
  const double plot_h = kPanelHeight - kMarginTop - kMarginBottom;
  struct Curve {
    const std::vector<double>* y;
    const char* colour;
    const char* dash;
    const char* label;
  };
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const BiasChangeCase& c = *panels[p];
    // The responses with their constant level on the line removed.
    BiasChangeSeries s = c.series;
    for (double& y : s.in_gravity) y -= c.gravity_offset_mgal;
    for (double& y : s.in_bias) y -= c.bias_offset_mgal;
    const double top = kPanelHeight * static_cast<double>(p) + kMarginTop;
    const double x_max = std::max(1.0, s.time_s.back() - c.line_start_s);
    double y_min = 0.0, y_max = 0.0;
    for (const auto* v : {&s.injected, &s.in_gravity, &s.in_bias})
      for (double y : *v)
        if (std::isfinite(y)) {
          y_min = std::min(y_min, y);
          y_max = std::max(y_max, y);
        }
    const double pad = 0.08 * std::max(y_max - y_min, 1e-9);
    y_min -= pad;
    y_max += pad;
    const auto px = [&](double t) { return kMarginLeft + plot_w * (t - c.line_start_s) / x_max; };
    const auto py = [&](double y) { return top + plot_h * (y_max - y) / (y_max - y_min); };
    svg << "<text x=\"" << kMarginLeft << "\" y=\"" << top - 12 << "\" font-size=\"14\">"
        << bias_change_kind_name(c.kind) << " of " << r.config.amplitude_mgal << " mGal on line "
        << c.line << ": share in gravity " << fixed(c.gravity_fraction, 2) << ", in bias "
        << fixed(c.bias_fraction, 2) << "</text>\n";
    svg << "<rect x=\"" << kMarginLeft << "\" y=\"" << top << "\" width=\"" << plot_w
        << "\" height=\"" << plot_h << "\" fill=\"none\" stroke=\"#888\"/>\n";
    const double ys = tick_step(y_max - y_min);
    for (long k = std::lround(std::ceil(y_min / ys)); static_cast<double>(k) * ys <= y_max; ++k) {
      const double y = static_cast<double>(k) * ys;  // exact multiples: no "-0.0"
      svg << "<line x1=\"" << kMarginLeft << "\" x2=\"" << kMarginLeft + plot_w << "\" y1=\"" << py(y)
          << "\" y2=\"" << py(y) << "\" stroke=\"#ddd\"/><text x=\"" << kMarginLeft - 6 << "\" y=\""
          << py(y) + 4 << "\" text-anchor=\"end\">" << fixed(k == 0 ? 0.0 : y, ys < 0.1 ? 2 : 1)
          << "</text>\n";
    }
    const double xs = tick_step(x_max);
    for (long k = 0; static_cast<double>(k) * xs <= x_max; ++k) {
      const double x = static_cast<double>(k) * xs;
      svg << "<text x=\"" << px(c.line_start_s + x) << "\" y=\"" << top + plot_h + 16
          << "\" text-anchor=\"middle\">" << fixed(x, 0) << "</text>\n";
    }
    svg << "<text x=\"" << kMarginLeft + plot_w / 2 << "\" y=\"" << top + plot_h + 34
        << "\" text-anchor=\"middle\">time since the line start (s)</text>\n"
        << "<text x=\"18\" y=\"" << top + plot_h / 2 << "\" transform=\"rotate(-90 18 "
        << top + plot_h / 2 << ")\" text-anchor=\"middle\">mGal</text>\n";
    const Curve curves[] = {{&s.injected, "black", "6,4", "injected (low-passed)"},
                            {&s.in_gravity, "#1f5fbf", "", "in the gravity product"},
                            {&s.in_bias, "#c0392b", "", "in the bias estimate"}};
    svg << "<text x=\"" << kMarginLeft + plot_w + 12.0 << "\" y=\"" << top + 90.0
        << "\" fill=\"#555\">(levels on the line removed)</text>\n";
    for (std::size_t k = 0; k < 3; ++k) {
      svg << "<polyline fill=\"none\" stroke=\"" << curves[k].colour << "\" stroke-width=\"1.8\"";
      if (*curves[k].dash) svg << " stroke-dasharray=\"" << curves[k].dash << "\"";
      svg << " points=\"";
      for (std::size_t i = 0; i < s.time_s.size(); ++i)
        if (std::isfinite((*curves[k].y)[i]))
          svg << fixed(px(s.time_s[i]), 1) << "," << fixed(py((*curves[k].y)[i]), 1) << " ";
      svg << "\"/>\n";
      const double ly = top + 20.0 + 20.0 * static_cast<double>(k);
      const double lx = kMarginLeft + plot_w + 12.0;
      svg << "<line x1=\"" << lx << "\" x2=\"" << lx + 24 << "\" y1=\"" << ly << "\" y2=\"" << ly
          << "\" stroke=\"" << curves[k].colour << "\" stroke-width=\"1.8\"";
      if (*curves[k].dash) svg << " stroke-dasharray=\"" << curves[k].dash << "\"";
      svg << "/><text x=\"" << lx + 30 << "\" y=\"" << ly + 4 << "\">" << curves[k].label
          << "</text>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace strapgrav
