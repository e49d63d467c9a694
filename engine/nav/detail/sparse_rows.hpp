/**
 * @file sparse_rows.hpp
 * @brief SparseRows: a fixed-size square matrix stored by its rows' non-zero
 *        entries, the products of the error-state covariance propagation
 *        (transition_third_order, KalmanFilter::predict, the RTS smoother)
 *        that exploit the sparsity of F and Φ. An internal of nav/ (and of
 *        estimation/, which links it).
 */
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace strapgrav::detail {

/**
 * @brief A fixed-size square matrix stored as its rows' non-zero entries, for
 *        products that exploit the sparsity of F (≈ 90 of 576 entries) and
 *        of Φ (the auxiliary rows have at most three). No allocation.
 * @tparam N dimension
 */
template <int N>
class SparseRows {
 public:
  /// Column-major dense matrix.
  using Matrix = Eigen::Matrix<double, N, N>;
  /// Row-major dense matrix (the operands of the products).
  using RowMajorMatrix = Eigen::Matrix<double, N, N, Eigen::RowMajor>;

  /// The non-zero entries of m (exact zeros are skipped). Branch-free: every
  /// entry is written and the cursor advances only past a non-zero, since the
  /// pattern of a transition matrix gives a branch no regularity to predict.
  explicit SparseRows(const Matrix& m) {
    int k = 0;
    for (int r = 0; r < N; ++r) {
      start_[static_cast<std::size_t>(r)] = k;
      for (int c = 0; c < N; ++c) {
        const double v = m(r, c);
        col_[static_cast<std::size_t>(k)] = c;
        val_[static_cast<std::size_t>(k)] = v;
        k += static_cast<int>(v != 0.0);
      }
    }
    start_[static_cast<std::size_t>(N)] = k;
  }

  /// Number of non-zero entries.
  [[nodiscard]] int nonzeros() const { return start_[static_cast<std::size_t>(N)]; }

  /// out = S · x (row-major operands; out must not alias x).
  template <class RowMajorOperand>
  void multiply(const RowMajorOperand& x, RowMajorMatrix& out) const {
    for (int r = 0; r < N; ++r) {
      auto row = out.row(r);
      row.setZero();
      for (int k = start_[static_cast<std::size_t>(r)]; k < start_[static_cast<std::size_t>(r) + 1];
           ++k)
        row.noalias() += val_[static_cast<std::size_t>(k)] * x.row(col_[static_cast<std::size_t>(k)]);
    }
  }

  /// S · P · Sᵀ for a symmetric P (two sparse products; the result
  /// symmetrized). P's column-major storage is read as row-major, which is P
  /// itself when P is exactly symmetric (Pᵀ otherwise: the same up to its
  /// asymmetry), so no copy is made of it.
  [[nodiscard]] Matrix sandwich(const Matrix& p) const {
    RowMajorMatrix y;
    multiply(Eigen::Map<const RowMajorMatrix>(p.data()), y);  // Y = S P
    const RowMajorMatrix yt = y.transpose();                  // Yᵀ = P Sᵀ
    RowMajorMatrix out;
    multiply(yt, out);  // S P Sᵀ
    return 0.5 * (out + out.transpose());
  }

 private:
  std::array<int, static_cast<std::size_t>(N + 1)> start_{};
  std::array<int, static_cast<std::size_t>(N * N)> col_{};
  std::array<double, static_cast<std::size_t>(N * N)> val_{};
};

}  // namespace strapgrav::detail
