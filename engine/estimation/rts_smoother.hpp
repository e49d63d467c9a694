/**
 * @file rts_smoother.hpp
 * @brief Fixed-interval Rauch–Tung–Striebel smoother for a closed-loop
 *        error-state Kalman filter, with bounded memory.
 *
 * ## The recursion (Rauch, Tung & Striebel 1965; Groves 2013 §3.4.2; Gelb 1974 §5.3)
 * For epochs k = 0…K with filter priors (x⁻_k, P⁻_k), posteriors
 * (x⁺_k, P⁺_k) and the transition Φ_k from epoch k to k+1:
 * ```
 * A_k   = P⁺_k Φ_kᵀ (P⁻_{k+1})⁻¹
 * x^s_k = x⁺_k + A_k (x^s_{k+1} − x⁻_{k+1})
 * P^s_k = P⁺_k + A_k (P^s_{k+1} − P⁻_{k+1}) A_kᵀ,     x^s_K = x⁺_K, P^s_K = P⁺_K
 * ```
 *
 * ## Closed loop: how the smoothed correction is formed
 * In closed loop the filter feeds its estimate back into the nominal (total)
 * state after each update and restarts the error state at zero. Let every
 * error-state vector of epoch k be expressed relative to that epoch's *prior*
 * nominal (the nominal before the feedback at k), and let f_k be the part of
 * x⁺_k that was fed back (f_k = x⁺_k in full closed loop, 0 in open loop).
 * Φ_k maps errors about the post-feedback nominal of k to errors about the
 * prior nominal of k+1, and the filter propagates x⁻_{k+1} = Φ_k (x⁺_k − f_k)
 * (= 0 in closed loop). In the coordinates of the post-feedback nominal of k
 * the filtered mean is x⁺_k − f_k, so the standard recursion gives
 * `x^s_k − f_k = (x⁺_k − f_k) + A_k (x^s_{k+1} − x⁻_{k+1})` — which is the
 * recursion above, unchanged, with x^s_k about the prior nominal of k. The
 * smoother therefore runs on the error states with zero feedback, and its
 * output at epoch k is the **correction** e_k = x^s_k − f_k about the stored
 * post-feedback total state (the filter's output at k): the smoothed total
 * state is that stored state with e_k removed (apply_correction). In full
 * closed loop x⁻ = 0 and x⁺ = f, so e_k = A_k (e_{k+1} + f_{k+1}): the
 * smoother carries the later feedbacks backwards through the gains. The
 * covariances are unchanged by feedback (reset Jacobian = I to first order).
 *
 * ## Memory
 * Each epoch is packed into one fixed-size record (Φ, x⁻, x⁺, f, the upper
 * triangles of P⁻ and P⁺, the caller's payload). Φ is stored on the pattern
 * of entries the caller declares can be non-zero (the error model's
 * structural pattern: 205 of 576 for strapgrav's 24 states, a third of each
 * record; every entry outside it is checked to be exactly zero). Records are kept in a
 * memory buffer of a configurable budget; a full buffer is appended to a
 * temporary file (std::tmpfile(), or an unlinked file in a given directory),
 * and the backward pass reads the file back chunk by chunk in reverse. Peak
 * memory is the budget plus O(N²), whatever the flight length.
 */
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/nav/detail/sparse_rows.hpp"

namespace strapgrav {

/// Where and how much the smoother stores.
struct SmootherStorage {
  /// Memory for records before they are spilled to disk, bytes (default 512 MiB).
  std::size_t memory_budget_bytes = std::size_t{512} << 20;
  /// Directory of the spill file; empty: std::tmpfile().
  std::string spill_directory{};
};

/**
 * @brief Fixed-size byte records appended in time order and drained newest
 *        first, with a memory budget beyond which full chunks go to a
 *        temporary file.
 *
 * The memory is a list of 4 MiB blocks allocated as needed (no zero-fill,
 * no copies on growth); a chunk is as many whole blocks as the budget holds
 * (at least one).
 */
class ReverseRecordStore {
 public:
  /**
   * @param record_bytes size of one record (> 0)
   * @param storage memory budget and spill directory
   */
  ReverseRecordStore(std::size_t record_bytes, const SmootherStorage& storage);
  ~ReverseRecordStore();
  ReverseRecordStore(const ReverseRecordStore&) = delete;
  ReverseRecordStore& operator=(const ReverseRecordStore&) = delete;

  /// Append one record of record_bytes bytes.
  void push(const void* record);
  /// Append one record and return its slot of record_bytes bytes to fill
  /// (valid until the next append).
  [[nodiscard]] unsigned char* append();
  /// Number of records stored.
  [[nodiscard]] std::size_t size() const { return spilled_ + count_; }
  /// Number of records written to the spill file.
  [[nodiscard]] std::size_t spilled_records() const { return spilled_; }
  /// Largest memory the blocks reached, bytes (the peak memory of the store).
  [[nodiscard]] std::size_t peak_buffer_bytes() const { return peak_bytes_; }
  /// Records per memory chunk.
  [[nodiscard]] std::size_t chunk_records() const { return capacity_; }

  /**
   * @brief Visit every record newest first, then empty the store.
   * @throws std::runtime_error on a read error of the spill file
   */
  void drain_reverse(const std::function<void(const unsigned char*)>& visit);

 private:
  [[nodiscard]] unsigned char* slot(std::size_t i) {
    return blocks_[i / block_records_].get() + (i % block_records_) * record_bytes_;
  }
  void open_spill_file();
  void spill_chunk();

  std::size_t record_bytes_;
  std::size_t block_records_;  // records per block
  std::size_t capacity_;       // records in memory (whole blocks)
  std::string spill_directory_;
  std::vector<std::unique_ptr<unsigned char[]>> blocks_;
  std::size_t count_ = 0;    // records in memory
  std::size_t spilled_ = 0;  // records in the file
  std::size_t peak_bytes_ = 0;
  std::FILE* file_ = nullptr;
};

/**
 * @brief Fixed-interval RTS smoother of a closed-loop error-state filter
 *        with N states (see the file comment for the closed-loop form).
 * @tparam N       number of error states
 * @tparam Payload trivially copyable data stored with each epoch (typically
 *                 the post-feedback total state)
 */
template <int N, class Payload>
class RtsSmoother {
  static_assert(std::is_trivially_copyable_v<Payload>,
                "the smoother payload is stored as raw bytes");

 public:
  /// Error-state vector.
  using Vector = Eigen::Matrix<double, N, 1>;
  /// Error-state matrix.
  using Matrix = Eigen::Matrix<double, N, N>;

  /// One filter epoch, as the forward pass leaves it.
  struct Epoch {
    double time_s = 0.0;                        ///< epoch time, s
    Matrix phi = Matrix::Identity();            ///< Φ from the previous epoch to this one
    Vector x_prior = Vector::Zero();            ///< x⁻ about this epoch's prior nominal
    Matrix p_prior = Matrix::Zero();            ///< P⁻
    Vector x_post = Vector::Zero();             ///< x⁺ after this epoch's updates
    Matrix p_post = Matrix::Zero();             ///< P⁺
    Vector feedback = Vector::Zero();           ///< f: the part of x⁺ fed back
    Payload payload{};                          ///< stored with the epoch
  };

  /// One smoothed epoch.
  struct Result {
    double time_s;             ///< epoch time, s
    Vector correction;         ///< e = x^s − f, about the post-feedback state
    Matrix p;                  ///< P^s
    Vector sigma;              ///< √diag P^s
    const Matrix& p_filtered;  ///< the filter's P⁺ of the epoch
    const Payload& payload;    ///< the stored payload
    /// The smoother gain A_k of this epoch (zero at the last epoch). With
    /// p_smoothed_next it gives the smoothed lag-one cross-covariance
    /// Cov(x_k, x_{k+1} | all data) = A_k P^s_{k+1} (Shumway & Stoffer 1982),
    /// the correlation of the smoothed errors of consecutive epochs.
    const Matrix& gain;
    /// P^s of the next (later) epoch (zero at the last epoch).
    const Matrix& p_smoothed_next;
  };

  /// Entries of Φ that can be non-zero (true); Φ must be exactly zero elsewhere.
  using Pattern = Eigen::Matrix<bool, N, N>;

  /**
   * @param storage     memory budget and spill location
   * @param phi_pattern the entries of Φ a record holds (default: all); the
   *                    others must be exactly zero in every epoch added
   */
  explicit RtsSmoother(const SmootherStorage& storage = {},
                       const Pattern& phi_pattern = Pattern::Constant(true))
      : phi_stored_(entries(phi_pattern, true)),
        phi_zero_(entries(phi_pattern, false)),
        store_(record_bytes(), storage) {}

  /// Size of one stored epoch with a dense Φ pattern (the largest), bytes.
  static constexpr std::size_t kRecordBytes =
      sizeof(double) * (1 + N * N + 3 * N + N * (N + 1)) + sizeof(Payload);

  /// Size of one stored epoch with this smoother's Φ pattern, bytes.
  [[nodiscard]] std::size_t record_bytes() const {
    return kRecordBytes - sizeof(double) * phi_zero_.size();
  }

  /**
   * @brief Append the next epoch (time order).
   * @throws std::invalid_argument if it is earlier than the previous one
   * @throws std::logic_error if Φ has a non-zero entry outside the pattern
   */
  void add(const Epoch& e) {
    if (!(e.time_s >= last_time_))
      throw std::invalid_argument("RTS smoother: epoch at t = " + std::to_string(e.time_s) +
                                  " s is before the previous one at t = " +
                                  std::to_string(last_time_) + " s");
    for (const int k : phi_zero_)
      if (e.phi.data()[k] != 0.0)
        throw std::logic_error("RTS smoother: Φ(" + std::to_string(k % N) + ", " +
                               std::to_string(k / N) + ") = " + std::to_string(e.phi.data()[k]) +
                               " at t = " + std::to_string(e.time_s) +
                               " s is outside the declared pattern of Φ");
    last_time_ = e.time_s;
    pack(e, store_.append());
  }

  /// Number of epochs stored.
  [[nodiscard]] std::size_t size() const { return store_.size(); }
  /// Number of epochs spilled to disk.
  [[nodiscard]] std::size_t spilled() const { return store_.spilled_records(); }
  /// Peak bytes of the record buffer.
  [[nodiscard]] std::size_t peak_buffer_bytes() const { return store_.peak_buffer_bytes(); }

  /**
   * @brief Run the backward pass; `sink` receives the epochs newest first.
   *        Consumes the stored epochs.
   * @throws std::runtime_error naming the epoch when a prior covariance is
   *         not positive definite on the active states or P^s has a
   *         negative variance
   */
  void run(const std::function<void(const Result&)>& sink) {
    bool first = true;
    Vector s_next = Vector::Zero();
    Matrix ps_next = Matrix::Zero();
    Vector x_prior_next = Vector::Zero();
    Matrix p_prior_next = Matrix::Zero();
    Matrix phi_next = Matrix::Identity();
    double t_next = 0.0;
    Matrix gain = Matrix::Zero();
    Epoch e;
    store_.drain_reverse([&](const unsigned char* rec) {
      unpack(rec, e);
      Vector s;
      Matrix ps;
      if (first) {
        s = e.x_post;
        ps = e.p_post;
        first = false;
      } else {
        gain = solve_prior(p_prior_next, times(phi_next, e.p_post), t_next).transpose();  // A_k
        s.noalias() = e.x_post + gain * (s_next - x_prior_next);
        // P^s = P⁺ + A D Aᵀ (symmetric: the upper triangle only, mirrored).
        const Matrix d = ps_next - p_prior_next;
        Matrix gd;
        gd.noalias() = gain * d;
        ps = e.p_post;
        ps.template triangularView<Eigen::Upper>() += gd * gain.transpose();
        ps.template triangularView<Eigen::StrictlyLower>() = ps.transpose();
      }
      Vector sigma;
      for (int i = 0; i < N; ++i) {
        const double v = ps(i, i);
        if (v < 0.0) {
          if (v < -kNegativeVarianceTolerance * e.p_post(i, i))
            throw std::runtime_error("RTS smoother: negative smoothed variance of state " +
                                     std::to_string(i) + " at t = " +
                                     std::to_string(e.time_s) + " s");
          sigma(i) = 0.0;
        } else {
          sigma(i) = std::sqrt(v);
        }
      }
      const Result r{e.time_s, s - e.feedback, ps, sigma, e.p_post, e.payload, gain, ps_next};
      sink(r);
      s_next = s;
      ps_next = ps;
      x_prior_next = e.x_prior;
      p_prior_next = e.p_prior;
      phi_next = e.phi;
      t_next = e.time_s;
    });
  }

 private:
  /// Relative size of a negative smoothed variance accepted as rounding.
  static constexpr double kNegativeVarianceTolerance = 1e-9;

  /**
   * Solve P⁻ X = B on the active states. States whose row and column of P⁻
   * are exactly zero (frozen, inactive) get a unit pivot: their rows of B
   * are zero too, so this equals the pseudo-inverse. The system is
   * equilibrated by the diagonal before the Cholesky factorization.
   */
  static Matrix solve_prior(const Matrix& p_prior, const Matrix& b, double t) {
    Vector scale;
    Matrix p = p_prior;
    for (int i = 0; i < N; ++i) {
      if (p(i, i) == 0.0 && p.row(i).isZero(0.0)) p(i, i) = 1.0;
      if (!(p(i, i) > 0.0))
        throw std::runtime_error("RTS smoother: prior covariance has a non-positive variance (" +
                                 std::to_string(p(i, i)) + ") of state " + std::to_string(i) +
                                 " at t = " + std::to_string(t) + " s");
      scale(i) = 1.0 / std::sqrt(p(i, i));
    }
    const Matrix pe = scale.asDiagonal() * p * scale.asDiagonal();
    const Eigen::LLT<Matrix> llt(pe);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error(
          "RTS smoother: prior covariance not positive definite at t = " + std::to_string(t) +
          " s");
    const Matrix be = scale.asDiagonal() * b;
    return scale.asDiagonal() * llt.solve(be);
  }

  /// Φ P with the sparse product when Φ is sparse (P symmetric).
  static Matrix times(const Matrix& phi, const Matrix& p) {
    const detail::SparseRows<N> sparse(phi);
    if (sparse.nonzeros() > N * N / 2) return phi * p;
    typename detail::SparseRows<N>::RowMajorMatrix out;
    sparse.multiply(typename detail::SparseRows<N>::RowMajorMatrix(p), out);
    return out;
  }

  // Records are raw bytes without alignment guarantees: every double goes
  // through memcpy (which the compiler turns into plain loads and stores).
  static unsigned char* put(unsigned char* out, const double* src, std::size_t n) {
    std::memcpy(out, src, n * sizeof(double));
    return out + n * sizeof(double);
  }
  static const unsigned char* get(const unsigned char* in, double* dst, std::size_t n) {
    std::memcpy(dst, in, n * sizeof(double));
    return in + n * sizeof(double);
  }
  static unsigned char* put_tri(unsigned char* out, const Matrix& m) {
    for (int c = 0; c < N; ++c) out = put(out, m.col(c).data(), static_cast<std::size_t>(c + 1));
    return out;
  }
  static const unsigned char* get_tri(const unsigned char* in, Matrix& m) {
    for (int c = 0; c < N; ++c) in = get(in, m.col(c).data(), static_cast<std::size_t>(c + 1));
    m.template triangularView<Eigen::StrictlyLower>() = m.transpose();
    return in;
  }

  /// Column-major indices of the entries of `pattern` equal to `value`.
  static std::vector<int> entries(const Pattern& pattern, bool value) {
    std::vector<int> k;
    for (int i = 0; i < N * N; ++i)
      if (pattern.data()[i] == value) k.push_back(i);
    return k;
  }

  void pack(const Epoch& e, unsigned char* out) const {
    constexpr auto n = static_cast<std::size_t>(N);
    out = put(out, &e.time_s, 1);
    for (const int k : phi_stored_) out = put(out, e.phi.data() + k, 1);
    out = put(out, e.x_prior.data(), n);
    out = put(out, e.x_post.data(), n);
    out = put(out, e.feedback.data(), n);
    out = put_tri(out, e.p_prior);
    out = put_tri(out, e.p_post);
    std::memcpy(out, &e.payload, sizeof(Payload));
  }

  void unpack(const unsigned char* in, Epoch& e) const {
    constexpr auto n = static_cast<std::size_t>(N);
    in = get(in, &e.time_s, 1);
    e.phi.setZero();
    for (const int k : phi_stored_) in = get(in, e.phi.data() + k, 1);
    in = get(in, e.x_prior.data(), n);
    in = get(in, e.x_post.data(), n);
    in = get(in, e.feedback.data(), n);
    in = get_tri(in, e.p_prior);
    in = get_tri(in, e.p_post);
    std::memcpy(&e.payload, in, sizeof(Payload));
  }

  std::vector<int> phi_stored_;  // column-major indices of Φ's stored entries
  std::vector<int> phi_zero_;    // … and of those that must be zero
  ReverseRecordStore store_;
  double last_time_ = -std::numeric_limits<double>::infinity();
};

}  // namespace strapgrav
