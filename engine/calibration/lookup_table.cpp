// Look-up of the table errors and the correction of samples (see lookup_table.hpp).
#include "engine/calibration/lookup_table.hpp"

#include <algorithm>
#include <cmath>

#include "engine/calibration/correction_flags.hpp"

namespace strapgrav {

namespace {

unsigned axis_flag(char name) {
  switch (name) {
    case 'T': return kCorrectionTemperatureClamped;
    case 'R':
    case 'P': return kCorrectionAttitudeClamped;
    default: return kCorrectionReadingClamped;
  }
}

/// Flags of RegularGrid::interpolate mapped onto CorrectionFlag bits.
unsigned map_flags(unsigned bits, const RegularGrid& g) {
  if (bits == 0) return 0;
  unsigned f = (bits & kGridUncoveredBit) != 0 ? kCorrectionUncovered : 0u;
  for (std::size_t k = 0; k < g.axes().size(); ++k)
    if ((bits & (1u << k)) != 0) f |= axis_flag(g.axes()[k].name);
  return f;
}

}  // namespace

Eigen::VectorXd LutThermalLayers::weights_at(double at_c) const {
  const auto n = static_cast<Eigen::Index>(node_temp_c.size());
  if (n == 1 || !(at_c > node_temp_c.front())) return level_z_weights.row(0).transpose();
  if (!(at_c < node_temp_c.back())) return level_z_weights.row(n - 1).transpose();
  const auto hi = static_cast<Eigen::Index>(std::upper_bound(node_temp_c.begin(), node_temp_c.end(), at_c) -
                                            node_temp_c.begin());
  const double u = (at_c - node_temp_c[static_cast<std::size_t>(hi - 1)]) /
                   (node_temp_c[static_cast<std::size_t>(hi)] - node_temp_c[static_cast<std::size_t>(hi - 1)]);
  return ((1.0 - u) * level_z_weights.row(hi - 1) + u * level_z_weights.row(hi)).transpose();
}

unsigned LookupTable::accel_error(double temp_c, double roll_rad, double pitch_rad, const Eigen::Vector3d& f,
                                  Eigen::Vector3d& e) const {
  unsigned flags = 0;
  double temp = temp_c;
  if (!std::isfinite(temp)) {
    temp = 0.5 * (temp_min_c + temp_max_c);
    flags |= kCorrectionNoTemperature;
  }
  double x[3];
  for (std::size_t gi = 0; gi < accel.size(); ++gi) {
    const RegularGrid& g = accel[gi];
    for (std::size_t k = 0; k < g.axes().size(); ++k) {
      const char n = g.axes()[k].name;
      x[k] = n == 'T' ? temp : n == 'R' ? roll_rad : n == 'P' ? pitch_rad : f[static_cast<Eigen::Index>(gi)];
    }
    if (g.components() == 3) {
      flags |= map_flags(g.interpolate(x, e.data()), g);
    } else {
      double v = 0.0;
      flags |= map_flags(g.interpolate(x, &v), g);
      e[static_cast<Eigen::Index>(gi)] = v;
    }
  }
  return flags;
}

unsigned LookupTable::gyro_error(double temp_c, double roll_rad, double pitch_rad, Eigen::Vector3d& e) const {
  e.setZero();
  if (gyro.empty()) return 0;
  unsigned flags = 0;
  double temp = temp_c;
  if (!std::isfinite(temp)) {
    temp = 0.5 * (temp_min_c + temp_max_c);
    flags |= kCorrectionNoTemperature;
  }
  const RegularGrid& g = gyro.front();
  double x[3];
  for (std::size_t k = 0; k < g.axes().size(); ++k) {
    const char n = g.axes()[k].name;
    x[k] = n == 'T' ? temp : n == 'R' ? roll_rad : pitch_rad;
  }
  return flags | map_flags(g.interpolate(x, e.data()), g);
}

unsigned LookupTable::correct(ImuSample& s, double roll_rad, double pitch_rad, double dt_s) const {
  Eigen::Vector3d e;
  unsigned flags = accel_error(s.temp_c, roll_rad, pitch_rad, s.dv_mps / dt_s, e);
  s.dv_mps -= e * dt_s;
  if (!gyro.empty()) {
    Eigen::Vector3d ew;
    flags |= gyro_error(s.temp_c, roll_rad, pitch_rad, ew);
    s.dtheta_rad -= ew * dt_s;
  }
  return flags;
}

}  // namespace strapgrav
