/**
 * @file kalman_filter.hpp
 * @brief A fixed-size linear Kalman filter: predict, Joseph-form update with
 *        χ² gating. The closed-loop gravimetry filter built on it is
 *        GravityFilter (gravity_filter.hpp).
 *
 * The covariance prediction exploits the sparsity of Φ (SparseRows,
 * nav/detail/sparse_rows.hpp); all matrices are fixed-size (no allocation).
 */
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <stdexcept>

#include "engine/nav/detail/sparse_rows.hpp"

namespace strapgrav {

/// χ² quantile, 3 degrees of freedom, p = 0.999.
inline constexpr double kChi2Dof3P999 = 16.266;
/// χ² quantile, 3 degrees of freedom, p = 0.9999 (the default gate).
inline constexpr double kChi2Dof3P9999 = 21.108;

/// Outcome of one measurement update.
template <int M>
struct UpdateResult {
  bool accepted = false;                                  ///< false: gated out, state unchanged
  double chi2 = 0.0;                                      ///< νᵀ S⁻¹ ν
  Eigen::Matrix<double, M, 1> innovation = Eigen::Matrix<double, M, 1>::Zero();  ///< ν = y − H x
};

/**
 * @brief Linear Kalman filter with N states and fixed-size matrices.
 *
 * predict: x ← Φx, P ← ΦPΦᵀ + Q_d. update: ν = y − Hx, S = HPHᵀ + R,
 * K = PHᵀS⁻¹, x ← x + Kν, P ← (I − KH) P (I − KH)ᵀ + K R Kᵀ (Joseph form,
 * Bucy & Joseph 1968; Groves 2013 eq. 3.58), P symmetrized.
 */
template <int N>
class KalmanFilter {
 public:
  /// State vector.
  using Vector = Eigen::Matrix<double, N, 1>;
  /// State matrix.
  using Matrix = Eigen::Matrix<double, N, N>;

  /// Zero state and covariance.
  KalmanFilter() = default;

  /**
   * @param x0 initial state
   * @param p0 initial covariance (symmetric, finite, non-negative diagonal)
   * @throws std::invalid_argument otherwise
   */
  KalmanFilter(const Vector& x0, const Matrix& p0) : x_(x0), p_(p0) {
    if (!x0.allFinite() || !p0.allFinite())
      throw std::invalid_argument("KalmanFilter: non-finite initial state or covariance");
    if ((p0 - p0.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * p0.cwiseAbs().maxCoeff())
      throw std::invalid_argument("KalmanFilter: initial covariance not symmetric");
    if (p0.diagonal().minCoeff() < 0.0)
      throw std::invalid_argument("KalmanFilter: initial covariance has a negative variance");
  }

  /// x ← Φx, P ← ΦPΦᵀ + Q_d (sparse products when Φ is at most 60 % full).
  void predict(const Matrix& phi, const Matrix& qd) { predict(phi, detail::SparseRows<N>(phi), qd); }

  /// predict with the non-zeros of Φ already gathered (the caller uses them
  /// for its own products too). Q_d must be symmetric.
  void predict(const Matrix& phi, const detail::SparseRows<N>& sparse_phi, const Matrix& qd) {
    x_ = (phi * x_).eval();
    if (sparse_phi.nonzeros() <= kSparseFraction * N * N) {
      // The sandwich is symmetrized, so P + Q_d is exactly symmetric.
      p_ = sparse_phi.sandwich(p_);
      p_ += qd;
      return;
    }
    Matrix tmp;
    tmp.noalias() = phi * p_;
    p_.noalias() = tmp * phi.transpose();
    p_ += qd;
    p_ = (0.5 * (p_ + p_.transpose())).eval();
  }

  /**
   * @brief Measurement update y = H x + v, v ~ N(0, R), with χ² gating.
   * @param gate_chi2 reject when νᵀS⁻¹ν exceeds it; ≤ 0 disables gating
   * @throws std::invalid_argument on a non-finite y, H or R, or when S is
   *         not positive definite (e.g. a zero σ)
   */
  template <int M>
  UpdateResult<M> update(const Eigen::Matrix<double, M, N>& h,
                         const Eigen::Matrix<double, M, 1>& y,
                         const Eigen::Matrix<double, M, M>& r, double gate_chi2) {
    if (!y.allFinite() || !h.allFinite() || !r.allFinite())
      throw std::invalid_argument("KalmanFilter::update: non-finite measurement, H or R");
    UpdateResult<M> out;
    out.innovation = y - h * x_;
    const Eigen::Matrix<double, N, M> pht = p_ * h.transpose();
    Eigen::Matrix<double, M, M> s = h * pht + r;
    s = (0.5 * (s + s.transpose())).eval();
    const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(s);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument(
          "KalmanFilter::update: innovation covariance not positive definite (zero or negative "
          "measurement σ?)");
    out.chi2 = out.innovation.dot(llt.solve(out.innovation));
    if (gate_chi2 > 0.0 && out.chi2 > gate_chi2) return out;
    const Eigen::Matrix<double, N, M> k = llt.solve(pht.transpose()).transpose();
    x_ += k * out.innovation;
    // Joseph form in factored order: A = (I − KH) P = P − K (PHᵀ)ᵀ (P is
    // symmetric), then A (I − KH)ᵀ = A − (A Hᵀ) Kᵀ. The same product as the
    // dense (I − KH) P (I − KH)ᵀ with N×M inner dimensions instead of N×N
    // (M = 3 here), so no dense N³ product per update.
    // (Coefficient-based products: with an inner dimension of M, the
    // blocked GEMM kernel costs more in packing than it saves.)
    Matrix a = p_;
    a.noalias() -= k.lazyProduct(pht.transpose());
    const Eigen::Matrix<double, N, M> aht = a.lazyProduct(h.transpose());
    p_ = a;
    p_.noalias() -= aht.lazyProduct(k.transpose());
    const Eigen::Matrix<double, N, M> kr = k * r;
    p_.noalias() += kr.lazyProduct(k.transpose());
    p_ = (0.5 * (p_ + p_.transpose())).eval();
    out.accepted = true;
    return out;
  }

  /// State estimate.
  [[nodiscard]] const Vector& x() const { return x_; }
  /// Covariance.
  [[nodiscard]] const Matrix& P() const { return p_; }
  /// Set the state to zero (after closed-loop feedback).
  void reset_state() { x_.setZero(); }

 private:
  /// Relative asymmetry of an initial covariance accepted as rounding.
  static constexpr double kSymmetryTolerance = 1e-12;
  /// Largest fill of Φ for which the sparse products are used.
  static constexpr double kSparseFraction = 0.6;
  Vector x_ = Vector::Zero();
  Matrix p_ = Matrix::Zero();
};

}  // namespace strapgrav
