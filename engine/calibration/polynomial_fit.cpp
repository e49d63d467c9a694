// Polynomial least squares (see polynomial_fit.hpp).
#include "engine/calibration/polynomial_fit.hpp"

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/types.hpp"

namespace strapgrav {

double eval_polynomial(const std::vector<double>& c, double x, double x_ref) {
  const double d = x - x_ref;
  double acc = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * d + *it;
  return acc;
}

std::vector<double> fit_polynomial(const std::vector<double>& x, const std::vector<double>& y,
                                   const std::vector<double>& sigma_y, double x_ref, int degree,
                                   std::vector<double>& coeff_sigma, double& rms) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const Eigen::Index m = degree + 1;
  if (n < m) throw InputError("polynomial fit: " + std::to_string(n) + " points for degree " + std::to_string(degree));
  Eigen::MatrixXd v(n, m);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double d = x[static_cast<std::size_t>(i)] - x_ref;
    double p = 1.0;
    for (Eigen::Index k = 0; k < m; ++k, p *= d) v(i, k) = p;
    b[i] = y[static_cast<std::size_t>(i)];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(v);
  if (qr.rank() < m)
    throw InputError("polynomial fit: the temperatures do not determine a degree-" + std::to_string(degree) + " polynomial");
  const Eigen::VectorXd c = qr.solve(b);
  const Eigen::VectorXd r = v * c - b;
  rms = std::sqrt(r.squaredNorm() / static_cast<double>(n));
  const Eigen::MatrixXd q = (v.transpose() * v).inverse();
  Eigen::MatrixXd cov;
  if (n > m) {
    cov = q * (r.squaredNorm() / static_cast<double>(n - m));
  } else if (sigma_y.size() == x.size()) {
    Eigen::VectorXd s2(n);
    for (Eigen::Index i = 0; i < n; ++i) s2[i] = sigma_y[static_cast<std::size_t>(i)] * sigma_y[static_cast<std::size_t>(i)];
    cov = q * v.transpose() * s2.asDiagonal() * v * q;
  } else {
    cov = Eigen::MatrixXd::Constant(m, m, kNaN);
  }
  coeff_sigma.assign(static_cast<std::size_t>(m), kNaN);
  for (Eigen::Index k = 0; k < m; ++k) coeff_sigma[static_cast<std::size_t>(k)] = std::sqrt(cov(k, k));
  return {c.data(), c.data() + c.size()};
}

}  // namespace strapgrav
