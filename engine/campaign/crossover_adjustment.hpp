/**
 * @file crossover_adjustment.hpp
 * @brief Levelling of a campaign by its crossovers: weighted least squares
 *        for a bias (optionally bias and drift) per line or per flight, with
 *        an explicit datum and robust rejection of outlier crossovers.
 *
 * Model (DESIGN.md "Crossovers and campaign adjustment"): the adjusted
 * product of a unit (a line, or a flight) is product − b − d·(t − t_mid),
 * t_mid the mid-time of the unit's samples. A crossover of units a and b
 * observes diff = dgd_a − dgd_b = (b_a + d_a·τ_a) − (b_b + d_b·τ_b) + noise,
 * τ = t − t_mid, weighted by 1/(σ_a² + σ_b²) from the products' σ (or all
 * equal when `weighted` is false, as GMT's x2sys_solve without -W).
 *
 * The normal equations are singular by one constant per connected group of
 * units (the biases can all move together): the datum fixes it, either the
 * mean bias of each group is zero (the minimum-norm solution) or a chosen
 * unit's bias is zero (its group; other groups keep the mean). Units that no
 * kept crossover reaches get no correction and are reported as not
 * connected; with the drift model, a unit's drift is estimated only when its
 * crossovers span at least `min_drift_span_s` of its time (else it stays 0:
 * a drift per short line absorbs signal, LESSONS.md). Drifts per line are
 * not all observable even then: on a grid of parallel lines and ties a
 * common drift of the lines is the same as a trend of the tie biases along
 * the lines. A prior σ on every drift (`drift_prior_mgal_per_h`, the size of
 * a navigation-grade closure drift) keeps those combinations at zero instead
 * of at whatever the rounding gives; the data override it where they
 * determine a drift.
 *
 * Robust rejection: after each solution the crossovers whose normalised
 * residual exceeds `reject_k` times the robust spread (1.4826 × median
 * absolute normalised residual) and is the largest of both its units are
 * rejected, and the system solved again, until none exceeds it (one per
 * unit and round: an outlier drags its units' corrections, and with them
 * their other crossovers' residuals, until it is gone).
 *
 * σ of each correction: the diagonal of the datum-constrained inverse of the
 * normal matrix, scaled by the a-posteriori variance factor vᵀWv/(m − u).
 */
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/campaign/crossovers.hpp"

namespace strapgrav {

/// The correction model per unit.
enum class AdjustmentModel {
  kBias,       ///< one constant per unit
  kBiasDrift,  ///< a constant and a linear drift per unit
};

/// What the unknowns belong to.
enum class AdjustmentUnit {
  kLine,    ///< each (flight, line)
  kFlight,  ///< each flight: all its lines share the correction
};

/// Options of `adjust_crossovers`.
struct AdjustmentOptions {
  AdjustmentModel model = AdjustmentModel::kBias;  ///< bias or bias and drift
  AdjustmentUnit unit = AdjustmentUnit::kLine;     ///< per line or per flight
  /// Datum: empty for mean zero, else "FLIGHT/LINE" (kLine) or "FLIGHT" (kFlight).
  std::string datum;
  bool weighted = true;            ///< weights from the products' σ
  double reject_k = 3.0;           ///< rejection threshold in robust σ (0: no rejection)
  double min_drift_span_s = 600.0; ///< shortest span of crossovers for a drift
  double drift_prior_mgal_per_h = 1.0;  ///< prior 1-σ of each drift (0: none)
  int max_iterations = 50;         ///< rejection rounds at most
};

/// The correction of one unit.
struct UnitCorrection {
  std::string flight;            ///< flight
  std::string line;              ///< line (empty for a flight unit)
  double t_mid_s = 0.0;          ///< reference time of the drift, s
  double bias_mgal = 0.0;        ///< b
  double drift_mgal_per_h = 0.0; ///< d
  double sigma_mgal = 0.0;       ///< 1-σ of b (NaN when not connected)
  double sigma_drift_mgal_per_h = 0.0;  ///< 1-σ of d (NaN when not estimated)
  std::size_t crossovers = 0;    ///< kept crossovers of this unit
  bool connected = false;        ///< some kept crossover reaches it
  bool drift_estimated = false;  ///< d was estimated (kBiasDrift, span long enough)
  /// The correction at time t: b + d·(t − t_mid), mGal.
  [[nodiscard]] double at(double time_s) const {
    return bias_mgal + drift_mgal_per_h * (time_s - t_mid_s) / 3600.0;
  }
};

/// The adjustment of a campaign.
struct AdjustmentResult {
  AdjustmentOptions options;              ///< as asked
  std::vector<UnitCorrection> units;      ///< one per unit, in order of first appearance
  std::vector<std::size_t> unit_of_line;  ///< the unit of each line given
  std::vector<bool> rejected;             ///< per crossover
  std::vector<double> diff_adjusted_mgal; ///< per crossover, after the corrections
  std::size_t used = 0;                   ///< crossovers kept
  double rms_before_mgal = 0.0;           ///< RMS of the kept crossovers before
  double rms_after_mgal = 0.0;            ///< … and after the adjustment
  double sigma0 = 1.0;                    ///< a-posteriori variance factor (square root)
  int iterations = 0;                     ///< solutions computed
};

/**
 * @brief Adjusts the lines' crossovers. InputError when the datum names no
 *        unit of the campaign.
 * @param lines the lines the crossovers were found on (find_crossovers)
 * @param crossovers their crossovers
 */
[[nodiscard]] AdjustmentResult adjust_crossovers(const std::vector<SurveyLine>& lines,
                                                 const std::vector<Crossover>& crossovers,
                                                 const AdjustmentOptions& options = {});

/// RMS of values (0 for none).
[[nodiscard]] double rms_of(const std::vector<double>& v);

}  // namespace strapgrav
