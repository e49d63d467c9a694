#include "engine/processing/product_warnings.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/core/units.hpp"
#include "engine/processing/cross_coupling_variance.hpp"
#include "engine/processing/held_bias_variance.hpp"

namespace strapgrav {

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

/// The closure test (see the file comment); nothing when it passes.
std::vector<ProductWarning> closure_warning(const std::vector<SmoothedEpoch>& epochs,
                                            const std::vector<TimeInterval>& statics, const Closure& cl,
                                            const ProcessingConfig& c) {
  const double sigma_mgal = closure_sigma_mgal(epochs, statics, cl, c);
  if (!std::isfinite(sigma_mgal) || !(std::abs(cl.closure_mgal) > kClosureSigmaFactor * sigma_mgal)) return {};
  ProductWarning w;
  w.code = "closure_exceeds_sigma";
  w.message = "the error of closure " + fixed(cl.closure_mgal, 2) + " mGal (drift " + fixed(cl.drift_mgal_per_h, 3) +
              " mGal/h over " + fixed(cl.duration_h, 2) + " h) exceeds " + fixed(kClosureSigmaFactor, 0) +
              " sigma of what the product's model allows (sigma " + fixed(sigma_mgal, 2) +
              " mGal): the stated sigma understates the vertical error (an unmodelled accelerometer drift, a "
              "thermal model that does not fit, or a wrong reference gravity)";
  w.figures = {{"closure_mgal", cl.closure_mgal},         {"drift_mgal_per_h", cl.drift_mgal_per_h},
               {"duration_h", cl.duration_h},             {"sigma_closure_mgal", sigma_mgal},
               {"k", kClosureSigmaFactor},                {"drift_correction", c.drift_correction}};
  return {w};
}

/// The notice that the uncalibrated thermal drift makes most of σ_D.
std::vector<ProductWarning> thermal_notice(const std::vector<SmoothedEpoch>& epochs,
                                           const std::vector<TimeInterval>& statics, const GravityProducts& p,
                                           const ProcessingConfig& c) {
  if (!c.hold_vertical_bias || c.raw || p.rows.empty()) return {};
  FilterImuModel thermal_only = c.imu;
  thermal_only.accel_bias_rw_mps2_per_rts = 0.0;
  std::vector<double> t;
  std::vector<double> sd;
  for (const ProductRow& r : p.rows)
    if (std::isfinite(r.sdg_mgal.z())) {
      t.push_back(r.time_s);
      sd.push_back(r.sdg_mgal.z());
    }
  if (t.empty()) return {};
  const std::vector<double> th = held_bias_sigma_mps2(epochs, t, statics, thermal_only,
                                                      c.drift_correction && p.closure.valid);
  double ss_thermal = 0.0, ss_total = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    ss_thermal += std::pow(th[i] / kMgal_mps2, 2);
    ss_total += sd[i] * sd[i];
  }
  const double n = static_cast<double>(t.size());
  const double rms_thermal = std::sqrt(ss_thermal / n), rms_total = std::sqrt(ss_total / n);
  if (!(rms_thermal > kThermalSigmaNotice_mgal && rms_thermal * rms_thermal > 0.5 * rms_total * rms_total)) return {};
  ProductWarning w;
  w.code = "sigma_dominated_by_thermal_drift";
  w.message = "the vertical sigma (RMS " + fixed(rms_total, 2) + " mGal) is mostly the thermal drift of the z "
              "accelerometer (RMS " + fixed(rms_thermal, 2) + " mGal, residual " +
              fixed(thermal_residual(c.imu), 3) + " of the profile's thermal model): no in-flight measurement "
              "separates it from gravity; a thermal calibration (process --calibration) or the drift correction "
              "removes most of it";
  w.figures = {{"sigma_d_rms_mgal", rms_total},
               {"thermal_sigma_rms_mgal", rms_thermal},
               {"accel_thermal_residual", thermal_residual(c.imu)}};
  return {w};
}

}  // namespace

double closure_sigma_mgal(const std::vector<SmoothedEpoch>& epochs, const std::vector<TimeInterval>& statics,
                          const Closure& cl, const ProcessingConfig& c) {
  if (!cl.valid || statics.size() < 2 || epochs.empty()) return kNaN;
  // The unseen bias change at the post-flight park, without the drift
  // correction (the closure is what that correction removes).
  const double t1 = statics.back().mid_s();
  const double bias_mps2 = held_bias_sigma_mps2(epochs, {t1}, statics, c.imu, false).front();
  const double coupling_mps2 = cross_coupling_sigma_mps2(epochs, {t1}, statics, c.imu, c.filter_length_s, false).front();
  // Each static estimate: the accelerometer white noise over the park, and
  // the reference gravity it is compared with (cancels in a relative closure).
  double var_mps4 = bias_mps2 * bias_mps2 + coupling_mps2 * coupling_mps2;
  for (const TimeInterval& st : {statics.front(), statics.back()})
    if (st.duration_s() > 0.0) var_mps4 += c.imu.vrw_mps_per_rts * c.imu.vrw_mps_per_rts / st.duration_s();
  double var_mgal2 = var_mps4 / (kMgal_mps2 * kMgal_mps2);
  if (!cl.relative) var_mgal2 += 2.0 * c.reference_sigma_mgal * c.reference_sigma_mgal;
  return std::sqrt(var_mgal2);
}

std::vector<ProductWarning> product_warnings(const std::vector<SmoothedEpoch>& epochs,
                                             const std::vector<TimeInterval>& statics, const GravityProducts& p,
                                             const ProcessingConfig& c) {
  std::vector<ProductWarning> out;
  if (c.hold_vertical_bias && !c.raw)
    for (ProductWarning& w : closure_warning(epochs, statics, p.closure, c)) out.push_back(std::move(w));
  for (ProductWarning& w : thermal_notice(epochs, statics, p, c)) out.push_back(std::move(w));
  return out;
}

void check_product_bounds(const std::vector<ProductRow>& rows) {
  static const char* const kNames[3] = {"dgn", "dge", "dgd"};
  for (const ProductRow& r : rows)
    for (int k = 0; k < 3; ++k) {
      const double v = r.dg_mgal[k];
      if (std::isfinite(v) && std::abs(v) > kPhysicalBound_mgal)
        throw InputError("process: the product is absurd: " + std::string(kNames[k]) + " reaches " + fixed(v, 1) +
                         " mGal at t = " + fixed(r.time_s, 1) + " s, beyond the physical bound of " +
                         fixed(kPhysicalBound_mgal, 0) +
                         " mGal (wrong IMU units or axes, a wrong lever arm, or a diverged filter); nothing written");
    }
}

nlohmann::json to_json(const std::vector<ProductWarning>& ws) {
  nlohmann::json a = nlohmann::json::array();
  for (const ProductWarning& w : ws) a.push_back({{"code", w.code}, {"message", w.message}, {"figures", w.figures}});
  return a;
}

std::vector<ProductWarning> line_plan_warnings(const LinePlanOutcome& plan) {
  std::vector<ProductWarning> out;
  for (const std::string& name : plan.not_flown)
    out.push_back({"planned_line_not_flown",
                   "lines.plan: planned line " + name + " was not flown (no pass covering " +
                       "lines.plan_min_coverage of it within the tolerances)",
                   {{"line", name}}});
  return out;
}

}  // namespace strapgrav
