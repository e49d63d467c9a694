/**
 * @file campaign_crossovers.hpp
 * @brief The crossover pipeline of a campaign, shared by `strapgrav
 *        crossovers` and `GET /v1/campaigns/{cid}/crossovers|products`:
 *        each flight's product split into line pieces, every intersection
 *        of two lines found, and the least-squares adjustment of their
 *        differences (DESIGN.md "Crossovers and campaign adjustment").
 *
 * The steps are the same whoever holds the products: the command line reads
 * product directories (the flight is the directory's base name), the
 * service reads each flight's latest successful job from PostgreSQL (the
 * flight is its id). One flight at a time is split into lines
 * (`add_flight`), so that a caller need not keep every product's rows, only
 * the line samples the search needs.
 */
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/campaign/crossover_adjustment.hpp"
#include "engine/campaign/crossovers.hpp"
#include "engine/formats/gravity_csv.hpp"

namespace strapgrav {

/// Smallest crossing angle of a campaign's crossovers by default, deg: below
/// it a crossover's position, hence its difference, is ill-determined
/// (CrossoverOptions::min_angle_deg); grid lines and ties meet at ≈ 90°.
inline constexpr double kCampaignMinCrossingAngle_deg = 20.0;

/// The search of a campaign's crossovers by default.
[[nodiscard]] inline CrossoverOptions campaign_search_defaults() {
  CrossoverOptions o;
  o.min_angle_deg = kCampaignMinCrossingAngle_deg;
  return o;
}

/// What the campaign pipeline is asked for.
struct CampaignCrossoverOptions {
  /// Largest time step inside a line, s (0: 3 median steps of each product,
  /// `default_max_gap_s`).
  double max_gap_s = 0.0;
  CrossoverOptions search = campaign_search_defaults();  ///< which intersections count
  AdjustmentOptions adjustment;    ///< model, datum, unit, weights, rejection
};

/// The crossovers of a campaign and their adjustment.
struct CampaignCrossovers {
  std::vector<std::string> flights;   ///< flight names, in the order added
  std::vector<SurveyLine> lines;      ///< every line piece of every flight
  std::vector<Crossover> crossovers;  ///< their intersections (find_crossovers)
  AdjustmentResult adjustment;        ///< the corrections (adjust_crossovers)
};

/// Largest time step inside a line: 3 median steps of the product (1 Hz: 3 s; 3 s for fewer than two rows).
[[nodiscard]] double default_max_gap_s(const std::vector<ProductRow>& rows);

/**
 * @brief Collects the line pieces of a campaign's flights one flight at a
 *        time, then finds and adjusts their crossovers.
 */
class CampaignCrossoverBuilder {
 public:
  /// @param options the pipeline's options (the adjustment's datum is checked by `finish`)
  explicit CampaignCrossoverBuilder(CampaignCrossoverOptions options) : options_(std::move(options)) {}

  /**
   * @brief Adds one flight's product: its rows split into line pieces
   *        (split_into_lines with the options' gap). InputError naming
   *        `field` when a flight of that name was added already.
   */
  void add_flight(const std::string& flight, const std::vector<ProductRow>& rows, const std::string& field);

  /**
   * @brief The crossovers of every line added and their adjustment (none
   *        and a zero adjustment for a campaign whose lines do not cross).
   *        InputError when the datum names no line of the campaign.
   */
  [[nodiscard]] CampaignCrossovers finish() &&;

 private:
  CampaignCrossoverOptions options_;
  CampaignCrossovers result_;
};

/**
 * @brief The rows of crossovers.csv as JSON objects keyed by its column
 *        names (crossover_columns(); diff = a − b, before and after the
 *        adjustment, `rejected` as a boolean).
 */
[[nodiscard]] nlohmann::json crossover_rows_json(const CampaignCrossovers& c);

}  // namespace strapgrav
