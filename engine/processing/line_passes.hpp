/**
 * @file line_passes.hpp
 * @brief Passes of a survey line: pieces of one line flown one after the
 *        other (the straight-and-level test broken by a gust) are one pass;
 *        a line flown again later is another pass, with its own id.
 */
#pragma once

#include <vector>

#include "engine/processing/line_detection.hpp"

namespace strapgrav {

/**
 * @brief Merges consecutive pieces (in the vector's order, which is the
 *        order of flight) that have the same id and direction (tracks within
 *        90°) and at most max_gap_s between them into one, spanning both
 *        and the samples between; the mean track is the longer piece's.
 */
[[nodiscard]] std::vector<DetectedLine> merge_pieces(std::vector<DetectedLine> pieces,
                                                     const std::vector<TrackSample>& track, double max_gap_s);

/// Renames the second and later passes of an id, in order of flight: ID.2, ID.3, ….
void number_passes(std::vector<DetectedLine>& lines);

}  // namespace strapgrav
