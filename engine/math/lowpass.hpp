/**
 * @file lowpass.hpp
 * @brief Zero-phase Gaussian low-pass of a regularly sampled series, the
 *        product filter of DESIGN.md: the filter length L is the period passed
 *        at half amplitude. The Gaussian impulse response of standard
 *        deviation σ_t has the frequency response exp(−2π²σ_t²f²); half
 *        amplitude at f = 1/L gives σ_t = L·√(ln 2 / 2)/π ≈ 0.1874·L.
 *
 * The filter runs on one contiguous segment (a survey line) at a time. Near
 * the ends the kernel is renormalised over the available samples (no
 * padding), so that a constant passes unchanged; the first and last ~σ_t·2
 * of a segment are therefore less filtered, which the product's σ reflects
 * only through the smoother. Missing samples (NaN) are skipped by the same
 * renormalisation.
 */
#pragma once

#include <vector>

namespace strapgrav {

/// σ_t of the Gaussian whose half-amplitude period is `length_s`.
[[nodiscard]] double gaussian_sigma_for_length(double length_s);

/**
 * @brief Zero-phase Gaussian low-pass.
 * @param x        samples at spacing dt_s (NaN = missing)
 * @param dt_s     sample spacing
 * @param length_s filter length L (half-amplitude period)
 * @return filtered samples (NaN where x is NaN)
 */
[[nodiscard]] std::vector<double> gaussian_lowpass(const std::vector<double>& x, double dt_s,
                                                   double length_s);

/**
 * @brief The same low-pass evaluated only at the given sample indices
 *        (decimation after filtering, without computing the skipped samples).
 */
[[nodiscard]] std::vector<double> gaussian_lowpass_at(const std::vector<double>& x, double dt_s,
                                                      double length_s,
                                                      const std::vector<std::size_t>& at);

/**
 * @brief The same low-pass of an irregularly sampled series (t ascending),
 *        evaluated at the times t_out: a normalised Gaussian-weighted mean of
 *        the samples within ±4σ_t (Nadaraya–Watson form of the same kernel).
 *        NaN where no sample lies within ±σ_t.
 */
[[nodiscard]] std::vector<double> gaussian_lowpass_times(const std::vector<double>& t,
                                                         const std::vector<double>& x,
                                                         double length_s,
                                                         const std::vector<double>& t_out);

/**
 * @brief Low-pass of a 1-σ series: the σ of a weighted mean of correlated
 *        errors is not known from σ alone; the weighted mean of σ assumes
 *        perfect correlation within the kernel, an upper bound. For the
 *        smoother's product use lowpass_variance.hpp, which has the
 *        cross-covariances (for a navigation-grade IMU this bound is about
 *        twice the actual error).
 */
[[nodiscard]] std::vector<double> gaussian_lowpass_sigma(const std::vector<double>& sigma,
                                                         double dt_s, double length_s);

}  // namespace strapgrav
