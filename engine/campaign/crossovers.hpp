/**
 * @file crossovers.hpp
 * @brief Crossovers of survey lines: every intersection of two lines of a
 *        campaign (within a flight and across flights), with both products
 *        interpolated there.
 *
 * A line is a time-ordered polyline of product samples. Intersections are
 * found between straight segments in the plane of longitude and latitude
 * (an affine image of any equirectangular projection, so the segment
 * parameters, and with them the interpolated values, do not depend on the
 * projection's reference latitude; GMT's x2sys_cross works in the same
 * plane). A uniform grid index over the segments' bounding boxes makes the
 * search O(n) in the number of segments for survey geometry (O(n log n) with
 * the sort of the candidates), instead of testing all pairs.
 *
 * Values at a crossover are interpolated linearly in the segment parameter
 * between the two samples of each line (along-track time, position, height,
 * δg_D and its σ), never across a gap in a line (a gap splits the line into
 * pieces, see `survey_lines_from_product`) nor past a line end.
 *
 * Degenerate geometry: segments that are collinear (a line re-flown along the
 * same track, overlapping legs) have no single intersection point and give
 * no crossover; an intersection at the shared vertex of two consecutive
 * segments of a line is reported once (segment parameters are half-open,
 * [0, 1), except at the last sample of a piece); a line that ends exactly on
 * another (a touching end) is a crossover.
 */
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/formats/gravity_csv.hpp"

namespace strapgrav {

/// One product sample on a line.
struct TrackPoint {
  double time_s = 0.0;     ///< GPS s
  double lat_deg = 0.0;    ///< latitude
  double lon_deg = 0.0;    ///< longitude
  double h_m = 0.0;        ///< ellipsoidal height
  double dgd_mgal = 0.0;   ///< δg down (the product)
  double sdgd_mgal = 0.0;  ///< its 1-σ (NaN when unknown)
};

/// A continuous piece of one survey line of one flight (samples in time order).
struct SurveyLine {
  std::string flight;              ///< the flight (product directory's name)
  std::string line;                ///< the line id ("L101", "T3", the plan's name)
  std::vector<TrackPoint> points;  ///< at least two samples
};

/// One intersection of two lines; "a" is the line listed first.
struct Crossover {
  std::size_t line_a = 0, line_b = 0;  ///< indices into the lines searched
  double lat_deg = 0.0, lon_deg = 0.0; ///< where the lines cross
  TrackPoint a, b;                     ///< each line interpolated there (time, height, δg_D, σ)
  /// The crossover difference a − b, mGal (x2sys's convention: track 1 − track 2).
  [[nodiscard]] double diff_mgal() const { return a.dgd_mgal - b.dgd_mgal; }
};

/// What `find_crossovers` looks for.
struct CrossoverOptions {
  /// Also intersections of two pieces of the same (flight, line) (a line
  /// that was interrupted and crosses itself is not a survey crossover).
  bool same_line = false;
  /// Skip crossovers whose two passes are closer in time than this, s (0:
  /// keep all; a line crossing the next line of a turn within seconds is
  /// not an independent comparison).
  double min_time_separation_s = 0.0;
  /// Skip crossovers whose lines meet at less than this angle, deg (0: keep
  /// all, as x2sys_cross does). Where two lines are nearly parallel (a line
  /// re-flown on the same track), a few metres of cross-track wander move the
  /// intersection by hundreds of metres along both, and one pair of lines
  /// can cross many times: those are not independent point comparisons.
  double min_angle_deg = 0.0;
};

/**
 * @brief Every intersection of two lines. Result sorted by (line_a, line_b,
 *        time_a_s); line_a < line_b. Samples with a non-finite position or
 *        δg are not part of any segment.
 */
[[nodiscard]] std::vector<Crossover> find_crossovers(const std::vector<SurveyLine>& lines,
                                                     const CrossoverOptions& options = {});

/**
 * @brief Splits a product's rows into line pieces: consecutive rows with the
 *        same non-empty line id, cut where the time step exceeds `max_gap_s`
 *        or a row has no finite position or δg_D. Pieces of fewer than two
 *        samples are dropped.
 * @param flight the flight's name given to every piece
 */
[[nodiscard]] std::vector<SurveyLine> split_into_lines(const std::string& flight,
                                                       const std::vector<ProductRow>& rows,
                                                       double max_gap_s);

}  // namespace strapgrav
