// Deflection of the vertical from the level poses (see deflection_estimate.hpp).
#include "engine/calibration/deflection_estimate.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "engine/calibration/detail/adjustment.hpp"
#include "engine/calibration/detail/hold_attitude.hpp"
#include "engine/core/error.hpp"
#include "engine/core/units.hpp"

namespace strapgrav {

using detail::c_bn_of;
using detail::kMinSigma_mps2;

DeflectionEstimate estimate_deflection(const std::vector<PoseAverage>& poses, double g) {
  std::vector<const PoseAverage*> level;
  for (const PoseAverage& p : poses)
    if (p.hold.pose.set == "level") level.push_back(&p);
  if (level.size() < 2)
    throw InputError("lut: the deflection adjustment needs the horizontal poses (pose set \"level\": upright, "
                     "turned by 180°, upside down) at each temperature; found " + std::to_string(level.size()));
  // Bias groups: temperature index and repetition.
  std::map<std::pair<int, int>, int> group_of;
  for (const PoseAverage* p : level) group_of.emplace(std::make_pair(p->hold.temp_index, p->hold.repetition), 0);
  int next = 0;
  for (auto& kv : group_of) kv.second = next++;
  std::vector<bool> up(static_cast<std::size_t>(next), false), down(static_cast<std::size_t>(next), false);
  for (const PoseAverage* p : level) {
    const auto gi = static_cast<std::size_t>(group_of[{p->hold.temp_index, p->hold.repetition}]);
    (p->avg.f_mps2.z() < 0.0 ? up : down)[gi] = true;
  }
  // Unknowns: ξ, η, then per group b_x, b_y [, c_x, c_y].
  std::vector<int> first(static_cast<std::size_t>(next));
  int u = 2;
  for (int gi = 0; gi < next; ++gi) {
    first[static_cast<std::size_t>(gi)] = u;
    u += (up[static_cast<std::size_t>(gi)] && down[static_cast<std::size_t>(gi)]) ? 4 : 2;
  }
  const auto rows = static_cast<Eigen::Index>(2 * level.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rows, u);
  Eigen::VectorXd l(rows), w(rows);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(u);
  for (int it = 0; it < 3; ++it) {
    const double nrm = std::sqrt(1.0 + x[0] * x[0] + x[1] * x[1]);
    a.setZero();
    for (std::size_t p = 0; p < level.size(); ++p) {
      const PoseAverage& pa = *level[p];
      const Eigen::Matrix3d c = c_bn_of(pa.hold);
      const auto gi = static_cast<std::size_t>(group_of[{pa.hold.temp_index, pa.hold.repetition}]);
      const bool both = up[gi] && down[gi];
      const double sgn = pa.avg.f_mps2.z() < 0.0 ? 1.0 : -1.0;
      const Eigen::Vector3d sig = pa.avg.f_sigma_mps2();
      for (int h = 0; h < 2; ++h) {
        const auto r = static_cast<Eigen::Index>(2 * p + static_cast<std::size_t>(h));
        a(r, 0) = c(h, 0) * g / nrm;
        a(r, 1) = c(h, 1) * g / nrm;
        a(r, first[gi] + h) = 1.0;
        if (both) a(r, first[gi] + 2 + h) = sgn;
        l[r] = pa.avg.f_mps2[h] + c(h, 2) * g / nrm;
        const double s = std::isfinite(sig[h]) ? std::max(sig[h], kMinSigma_mps2) : kMicroG_mps2;
        w[r] = 1.0 / (s * s);
      }
    }
    const Eigen::VectorXd sw = w.cwiseSqrt();
    const Eigen::MatrixXd aw = sw.asDiagonal() * a;
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(aw);
    if (qr.rank() < u)
      throw InputError("lut: the horizontal poses do not separate the deflection of the vertical from the "
                       "sensor biases: each temperature needs the level poses turned by 180° (pose set \"level\")");
    x = qr.solve(sw.asDiagonal() * l);
  }
  const Eigen::VectorXd res = a * x - l;
  const double red = static_cast<double>(rows - u);
  const double s0sq = red > 0 ? res.dot(w.asDiagonal() * res) / red : 1.0;
  const Eigen::MatrixXd cov = s0sq * (a.transpose() * w.asDiagonal() * a).inverse();
  DeflectionEstimate d;
  d.estimated = true;
  d.xi_rad = x[0];
  d.eta_rad = x[1];
  d.sigma_xi_rad = std::sqrt(cov(0, 0));
  d.sigma_eta_rad = std::sqrt(cov(1, 1));
  d.level_poses = static_cast<int>(level.size());
  d.groups = next;
  d.rms_residual_mps2 = std::sqrt(res.squaredNorm() / static_cast<double>(rows));
  return d;
}

}  // namespace strapgrav
