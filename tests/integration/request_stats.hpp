/**
 * @file request_stats.hpp
 * @brief What a load test records of its requests, shared by its threads:
 *        count and latency per kind of request, and every unexpected answer
 *        (status or connection error), of which the first few are kept
 *        verbatim for the failure message.
 */
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace strapgrav::testing {

/// Latencies per request kind and the unexpected answers, thread-safe.
class RequestStats {
 public:
  /// Records one request of `kind` that took `ms` milliseconds.
  void record(const std::string& kind, double ms) {
    std::lock_guard lock(m_);
    latencies_ms_[kind].push_back(ms);
  }

  /// Records an unexpected answer of a request of `kind`; `what` says which.
  void fail(const std::string& kind, const std::string& what) {
    std::lock_guard lock(m_);
    ++failures_;
    if (first_failures_.size() < kKeptFailures) first_failures_.push_back(kind + ": " + what.substr(0, 400));
  }

  /// Unexpected answers so far.
  [[nodiscard]] std::size_t failures() const {
    std::lock_guard lock(m_);
    return failures_;
  }

  /// The first few unexpected answers, one per line.
  [[nodiscard]] std::string first_failures() const {
    std::lock_guard lock(m_);
    std::ostringstream s;
    for (const auto& f : first_failures_) s << "  " << f << "\n";
    return s.str();
  }

  /// Requests of `kind` recorded.
  [[nodiscard]] std::size_t count(const std::string& kind) const {
    std::lock_guard lock(m_);
    auto it = latencies_ms_.find(kind);
    return it == latencies_ms_.end() ? 0 : it->second.size();
  }

  /// One "[ measure ]" line per kind: count, p50 and p99 latency (nearest rank).
  [[nodiscard]] std::string report() const {
    std::lock_guard lock(m_);
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(1);
    for (auto [kind, v] : latencies_ms_) {
      std::sort(v.begin(), v.end());
      s << "[ measure ] " << kind << ": " << v.size() << " requests, p50 " << rank(v, 0.50) << " ms, p99 "
        << rank(v, 0.99) << " ms, max " << v.back() << " ms\n";
    }
    return s.str();
  }

 private:
  static constexpr std::size_t kKeptFailures = 8;  ///< unexpected answers quoted in the failure message

  /// The nearest-rank quantile `q` of sorted, non-empty `v`.
  static double rank(const std::vector<double>& v, double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
  }

  mutable std::mutex m_;
  std::map<std::string, std::vector<double>> latencies_ms_;
  std::size_t failures_ = 0;
  std::vector<std::string> first_failures_;
};

/// Milliseconds since `t0`.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace strapgrav::testing
