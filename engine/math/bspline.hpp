/**
 * @file bspline.hpp
 * @brief Uniform quintic B-spline of one channel, with derivatives up to the
 *        second order. It is the representation of the simulator's truth
 *        trajectory: C⁴-continuous, so that specific force and angular rate
 *        (second and first derivatives) are smooth and the IMU increments can
 *        be integrated exactly by Gauss–Legendre quadrature.
 *
 * The spline approximates (does not interpolate) its control points: the
 * control point c_k sits at time t0 + k·h and the curve on [t0 + k·h,
 * t0 + (k+1)·h) is the basis-matrix product of c_{k−2} … c_{k+3}
 * (de Boor, "A Practical Guide to Splines", ch. IX; uniform basis matrix).
 * Evaluation outside [t0, t0 + (n−1)·h] clamps the control index (constant
 * extension), which is exact for the static periods at both ends.
 */
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace strapgrav {

/// Value and first two time derivatives of a spline channel.
struct SplineValue {
  double value;  ///< s(t)
  double d1;     ///< ds/dt
  double d2;     ///< d²s/dt²
};

/**
 * @brief Uniform quintic B-spline s(t) with control points on a regular grid.
 */
class QuinticBSpline {
 public:
  QuinticBSpline() = default;
  /**
   * @param t0_s     time of control point 0
   * @param h_s      control-point spacing
   * @param control  control points c_0 … c_{n−1} (n ≥ 1)
   */
  QuinticBSpline(double t0_s, double h_s, std::vector<double> control)
      : t0_(t0_s), h_(h_s), c_(std::move(control)) {}

  /// Evaluates s, ds/dt and d²s/dt² at t.
  [[nodiscard]] SplineValue eval(double t_s) const {
    const double s = (t_s - t0_) / h_;
    const double k = std::floor(s);
    const double u = s - k;
    const auto ki = static_cast<long>(k);
    const long n = static_cast<long>(c_.size());
    std::array<double, 6> p{};
    for (int j = 0; j < 6; ++j) p[static_cast<std::size_t>(j)] = c_[static_cast<std::size_t>(std::clamp(ki - 2 + j, 0L, n - 1))];
    // Coefficients of u^0 … u^5 from the uniform quintic basis matrix (×120).
    const double a0 = p[0] + 26 * p[1] + 66 * p[2] + 26 * p[3] + p[4];
    const double a1 = -5 * p[0] - 50 * p[1] + 50 * p[3] + 5 * p[4];
    const double a2 = 10 * p[0] + 20 * p[1] - 60 * p[2] + 20 * p[3] + 10 * p[4];
    const double a3 = -10 * p[0] + 20 * p[1] - 20 * p[3] + 10 * p[4];
    const double a4 = 5 * p[0] - 20 * p[1] + 30 * p[2] - 20 * p[3] + 5 * p[4];
    const double a5 = -p[0] + 5 * p[1] - 10 * p[2] + 10 * p[3] - 5 * p[4] + p[5];
    const double v = a0 + u * (a1 + u * (a2 + u * (a3 + u * (a4 + u * a5))));
    const double dv = a1 + u * (2 * a2 + u * (3 * a3 + u * (4 * a4 + u * 5 * a5)));
    const double ddv = 2 * a2 + u * (6 * a3 + u * (12 * a4 + u * 20 * a5));
    constexpr double kInv120 = 1.0 / 120.0;
    return {v * kInv120, dv * kInv120 / h_, ddv * kInv120 / (h_ * h_)};
  }

  /// Time of the first control point.
  [[nodiscard]] double t0() const { return t0_; }
  /// Control-point spacing.
  [[nodiscard]] double spacing() const { return h_; }
  /// Number of control points.
  [[nodiscard]] std::size_t size() const { return c_.size(); }

 private:
  double t0_ = 0.0;
  double h_ = 1.0;
  std::vector<double> c_;
};

}  // namespace strapgrav
