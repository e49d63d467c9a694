/**
 * @file rtklib_pos.hpp
 * @brief RTKLIB position solutions (`.pos`, rnx2rtkp / rtkpost output).
 *
 * `%` lines are comments and header; the last `%` line before the data names
 * the columns (LESSONS.md "Formats"):
 *   %  GPST  latitude(deg) longitude(deg) height(m) Q ns sdn(m) sde(m) sdu(m)
 *      sdne(m) sdeu(m) sdun(m) age(s) ratio [vn(m/s) ve(m/s) vu(m/s) sdvn sdve
 *      sdvu sdvne sdveu sdvun]
 * or the ECEF form with x-ecef(m) y-ecef(m) z-ecef(m) and sdx sdy sdz sdxy
 * sdyz sdzx (velocities vx-ecef vy-ecef vz-ecef), converted to geodetic
 * WGS84 latitude, longitude and ellipsoidal height with the σ rotated into
 * NED. The time is `yyyy/mm/dd hh:mm:ss.sss` or `week seconds`, in the time
 * system the header names (GPST, UTC: converted to GPS with the leap seconds
 * of the date). Latitude/longitude in degrees or as `d m s` (header
 * `latitude(d'")`). RTKLIB's signed off-diagonal σ (sign(c)·√|c|) are
 * read as covariances. A σ of 0 (RTKLIB's and write_rtklib_pos's "not
 * estimated") reads as absent (NaN: the processing's default σ); a negative
 * σ, a number that is not finite, or ECEF σ that are not a covariance are
 * refused naming the line.
 *
 * The quality flag Q (1 fix, 2 float, 3 SBAS, 4 DGPS, 5 single, 6 PPP):
 * solutions whose Q is not in `accept_q` are left out and counted.
 * Heights that are not ellipsoidal (a header naming geodetic/geoid heights)
 * are refused: DESIGN.md needs WGS84 ellipsoidal heights.
 */
#pragma once

#include <set>
#include <istream>
#include <string>
#include <vector>

#include "engine/core/types.hpp"

namespace strapgrav {

/// What the .pos reader keeps.
struct PosReadOptions {
  std::set<int> accept_q{1, 2};  ///< quality flags kept (fixed and float by default)
};

/// A .pos file read whole.
struct PosFile {
  std::vector<GnssFix> fixes;    ///< kept solutions (GPS seconds, WGS84, NED σ)
  std::size_t rejected_q = 0;    ///< solutions left out for their quality flag
  bool ecef = false;             ///< the file was in ECEF
  bool has_velocity = false;     ///< the file had velocity columns (outvel)
  std::string time_system;       ///< "GPST" or "UTC" as the header said
};

/// True when text looks like a .pos file (starts with `%` comment lines and names RTKLIB or the columns).
[[nodiscard]] bool looks_like_rtklib_pos(const std::string& head);

/// Reads a .pos file; InputError naming the file and line.
[[nodiscard]] PosFile read_rtklib_pos(const std::string& path, const PosReadOptions& options = {});

/// Reads .pos text from a stream, line by line; errors name `name` and the line.
[[nodiscard]] PosFile read_rtklib_pos(std::istream& in, const std::string& name, const PosReadOptions& options = {});

/// Reads .pos text held in memory; errors name `name`.
[[nodiscard]] PosFile read_rtklib_pos_text(const std::string& text, const std::string& name,
                                           const PosReadOptions& options = {});

/**
 * @brief Writes fixes as an llh .pos file with GPST calendar time, Q = 1,
 *        σ from the fixes (0 when absent) and, when `with_velocity`, the
 *        outvel columns (for tests and conversions).
 */
void write_rtklib_pos(const std::vector<GnssFix>& fixes, bool with_velocity, const std::string& path);

}  // namespace strapgrav
