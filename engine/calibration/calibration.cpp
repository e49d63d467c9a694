// The calibration document and its application (see calibration.hpp).
#include "engine/calibration/calibration.hpp"

#include <cmath>
#include <algorithm>
#include <array>
#include <fstream>

#include "engine/calibration/detail/document_json.hpp"
#include "engine/calibration/lut_document.hpp"
#include "engine/calibration/thermal_document.hpp"
#include "engine/formats/json_reader.hpp"

namespace strapgrav {

using detail::num_or_null;

namespace {

/// Index of a CorrectionFlag bit in the counters.
int flag_index(unsigned bit) {
  int i = 0;
  while (bit > 1u) {
    bit >>= 1;
    ++i;
  }
  return i;
}

constexpr int kFlagCount = 5;

}  // namespace

std::string to_string(CalibrationMethod m) {
  switch (m) {
    case CalibrationMethod::Bsc: return "bsc";
    case CalibrationMethod::Bssc: return "bssc";
    case CalibrationMethod::Thermal: return "thermal";
    case CalibrationMethod::Lut: return "lut";
  }
  return "bsc";
}

CalibrationMethod calibration_method_from_string(const std::string& s) {
  for (CalibrationMethod m : {CalibrationMethod::Bsc, CalibrationMethod::Bssc, CalibrationMethod::Thermal, CalibrationMethod::Lut})
    if (to_string(m) == s) return m;
  throw InputError("calibration: unknown method \"" + s + "\" (known: bsc, bssc, thermal, lut)");
}

nlohmann::json to_json(const CalibrationDocument& d) {
  nlohmann::json j = {{"format", kCalibrationFormat},
                      {"format_version", kCalibrationFormatVersion},
                      {"method", to_string(d.method)},
                      {"imu_serial", d.imu_serial},
                      {"temperature_range_c", {num_or_null(d.temp_min_c), num_or_null(d.temp_max_c)}},
                      {"created_utc", d.created_utc},
                      {"software", d.software},
                      {"source", d.source}};
  switch (d.method) {
    case CalibrationMethod::Bsc:
    case CalibrationMethod::Bssc:
      if (!d.bsc) throw InputError("calibration: method " + to_string(d.method) + " without its parameters");
      j["bsc"] = to_json(*d.bsc);
      break;
    case CalibrationMethod::Thermal:
      if (!d.thermal) throw InputError("calibration: method thermal without its parameters");
      j["thermal"] = to_json(*d.thermal);
      break;
    case CalibrationMethod::Lut:
      if (!d.lut) throw InputError("calibration: method lut without its table");
      j["lut"] = to_json(*d.lut);
      break;
  }
  return j;
}

CalibrationDocument calibration_from_json(const nlohmann::json& j) {
  JsonObject o(j, "calibration");
  const std::string format = o.string("format");
  if (format != kCalibrationFormat)
    o.fail("format", "expected \"" + std::string(kCalibrationFormat) + "\" (got \"" + format + "\")");
  const long version = o.integer("format_version", 1);
  if (version > kCalibrationFormatVersion)
    o.fail("format_version", "version " + std::to_string(version) + " was written by a newer strapgrav; this one reads up to " +
                                 std::to_string(kCalibrationFormatVersion));
  CalibrationDocument d;
  d.method = calibration_method_from_string(o.string("method"));
  d.imu_serial = o.string_or("imu_serial", "");
  if (const nlohmann::json* r = o.raw("temperature_range_c")) {
    if (!r->is_array() || r->size() != 2) o.fail("temperature_range_c", "expected [min, max]");
    d.temp_min_c = (*r)[0].is_number() ? (*r)[0].get<double>() : kNaN;
    d.temp_max_c = (*r)[1].is_number() ? (*r)[1].get<double>() : kNaN;
  }
  d.created_utc = o.string_or("created_utc", "");
  d.software = o.string_or("software", "");
  if (const nlohmann::json* s = o.raw("source")) {
    if (!s->is_object()) o.fail("source", "expected an object");
    d.source = *s;
  }
  switch (d.method) {
    case CalibrationMethod::Bsc:
    case CalibrationMethod::Bssc: {
      JsonObject b = o.object("bsc");
      d.bsc = bsc_result_from_json(b);
      if (d.bsc->asymmetric != (d.method == CalibrationMethod::Bssc))
        o.fail("bsc.model", "does not match the method " + to_string(d.method));
      break;
    }
    case CalibrationMethod::Thermal: {
      JsonObject t = o.object("thermal");
      d.thermal = thermal_calibration_from_json(t);
      break;
    }
    case CalibrationMethod::Lut: {
      JsonObject t = o.object("lut");
      d.lut = lookup_table_from_json(t);
      break;
    }
  }
  o.finish();
  return d;
}

CalibrationDocument read_calibration(const std::string& path) {
  const nlohmann::json j = read_json_file(path);
  try {
    return calibration_from_json(j);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

void write_calibration(const CalibrationDocument& d, const std::string& path) {
  const nlohmann::json j = to_json(d);
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot create");
  out << j.dump(2) << "\n";
  if (!out) throw InputError(path + ": write failed");
}

unsigned apply(const CalibrationDocument& d, ImuSample& s, double roll_rad, double pitch_rad, double dt_s) {
  switch (d.method) {
    case CalibrationMethod::Bsc:
    case CalibrationMethod::Bssc: {
      const BscResult& b = *d.bsc;
      s.dv_mps = b.accel.corrected(s.dv_mps / dt_s) * dt_s;
      if (b.gyro_applied) s.dtheta_rad -= b.gyro_bias_radps * dt_s;
      return 0;
    }
    case CalibrationMethod::Thermal: {
      const ThermalCalibration& t = *d.thermal;
      bool clamped = false;
      unsigned flags = std::isfinite(s.temp_c) ? 0u : kCorrectionNoTemperature;
      if (t.is_zbias()) {
        s.dv_mps.z() -= t.zbias_at(s.temp_c, &clamped) * dt_s;
      } else {
        s.dv_mps = t.model_at(s.temp_c, &clamped).corrected(s.dv_mps / dt_s) * dt_s;
        if (t.gyro_applied) s.dtheta_rad -= t.gyro_bias_radps * dt_s;
      }
      if (clamped && std::isfinite(s.temp_c)) flags |= kCorrectionTemperatureClamped;
      return flags;
    }
    case CalibrationMethod::Lut:
      return d.lut->correct(s, roll_rad, pitch_rad, dt_s);
  }
  return 0;
}

// ----------------------------------------------------------------------------

ImuCorrector::ImuCorrector(const CalibrationDocument& d, double first_dt_s) : d_(d), first_dt_s_(first_dt_s) {
  if (!(first_dt_s > 0.0)) throw InputError("correct: the first sample interval must be > 0");
}

unsigned ImuCorrector::correct(ImuSample& s, double roll_rad, double pitch_rad) {
  const double dt = std::isfinite(last_t_) ? s.time_s - last_t_ : first_dt_s_;
  if (!(dt > 0.0)) throw InputError("correct: time not increasing at t = " + std::to_string(s.time_s));
  last_t_ = s.time_s;
  const unsigned flags = apply(d_, s, roll_rad, pitch_rad, dt);
  ++samples_;
  for (int i = 0; i < kFlagCount; ++i)
    if ((flags & (1u << i)) != 0) ++counts_[i];
  return flags;
}

void ImuCorrector::restart() {
  last_t_ = kNaN;
  samples_ = 0;
  for (long& c : counts_) c = 0;
}

long ImuCorrector::flagged(CorrectionFlag bit) const {
  const int i = flag_index(static_cast<unsigned>(bit));
  return i < kFlagCount ? counts_[i] : 0;
}

CalibrationHook make_calibration_hook(CalibrationDocument doc, double nominal_dt_s, TableAttitude attitude) {
  CalibrationHook h;
  h.doc = std::make_shared<const CalibrationDocument>(std::move(doc));
  h.corrector = std::make_shared<ImuCorrector>(*h.doc, nominal_dt_s);
  // The apparent attitude: the level attitude of the mean specific force
  // over the last second, kept in 0.1-s blocks so that the two arctangents
  // run ten times a second rather than per sample (the table is smooth over
  // degrees; the window then moves in 0.1-s steps).
  constexpr double kBlock_s = 0.1;
  constexpr std::size_t kBlocks = 10;  // kBlocks × kBlock_s = the 1-s window
  struct Window {
    std::array<Eigen::Vector3d, kBlocks> dv{};  // complete blocks: sum of Δv
    std::array<double, kBlocks> span_s{};       // and their lengths
    std::size_t filled = 0, next = 0;
    Eigen::Vector3d cur_dv = Eigen::Vector3d::Zero();  // the block being summed
    double cur_start_s = kNaN;                         // its start (end of the previous sample)
    double roll_rad = kNaN, pitch_rad = kNaN;
  };
  auto win = std::make_shared<Window>();
  const bool apparent = attitude == TableAttitude::SpecificForce && h.doc->method == CalibrationMethod::Lut;
  // The lambda owns the document and the corrector (shared), so the hook
  // stays valid when copied into process_flight.
  h.correct = [doc_keep = h.doc, c = h.corrector, win, apparent, nominal_dt_s](ImuSample& s, double roll_rad,
                                                                             double pitch_rad) {
    if (std::isfinite(c->last_time_s()) && !(s.time_s > c->last_time_s())) {
      c->restart();
      *win = Window{};
    }
    if (apparent) {
      Window& w = *win;
      if (!std::isfinite(w.cur_start_s)) w.cur_start_s = s.time_s - nominal_dt_s;
      w.cur_dv += s.dv_mps;
      const double cur_span_s = s.time_s - w.cur_start_s;
      const bool block_done = cur_span_s >= kBlock_s;
      if (block_done) {
        w.dv[w.next] = w.cur_dv;
        w.span_s[w.next] = cur_span_s;
        w.next = (w.next + 1) % kBlocks;
        if (w.filled < kBlocks) ++w.filled;
        w.cur_dv.setZero();
        w.cur_start_s = s.time_s;
      }
      if (block_done || w.filled == 0) {  // until the first block: every sample
        Eigen::Vector3d sum = w.cur_dv;
        double span = s.time_s - w.cur_start_s;
        for (std::size_t k = 0; k < w.filled; ++k) {
          sum += w.dv[k];
          span += w.span_s[k];
        }
        const auto rp = level_attitude(sum / span);
        w.roll_rad = rp[0];
        w.pitch_rad = rp[1];
      }
      roll_rad = w.roll_rad;
      pitch_rad = w.pitch_rad;
    }
    (void)c->correct(s, roll_rad, pitch_rad);
  };
  return h;
}

nlohmann::json calibration_summary(const CalibrationHook& h) {
  const CalibrationDocument& d = *h.doc;
  std::string method = to_string(d.method);
  if (d.method == CalibrationMethod::Thermal && d.thermal) method.append(" (").append(d.thermal->model).append(")");
  if (d.method == CalibrationMethod::Lut && d.lut) method.append(" (").append(to_string(d.lut->space)).append(")");
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  const ImuCorrector& c = *h.corrector;
  return {{"method", method},
          {"imu_serial", d.imu_serial},
          {"temperature_range_c", {num(d.temp_min_c), num(d.temp_max_c)}},
          {"created_utc", d.created_utc},
          {"samples_corrected", c.samples()},
          {"samples_temperature_clamped", c.flagged(kCorrectionTemperatureClamped)},
          {"samples_without_temperature", c.flagged(kCorrectionNoTemperature)},
          {"samples_attitude_clamped", c.flagged(kCorrectionAttitudeClamped)},
          {"samples_reading_clamped", c.flagged(kCorrectionReadingClamped)},
          {"samples_uncovered", c.flagged(kCorrectionUncovered)}};
}

std::array<double, 2> level_attitude(const Eigen::Vector3d& f) {
  return {std::atan2(-f.y(), -f.z()), std::atan2(f.x(), std::hypot(f.y(), f.z()))};
}

}  // namespace strapgrav
