/**
 * @file correction_flags.hpp
 * @brief What a calibration correction could not do exactly: the flag bits
 *        returned by every correction of engine/calibration/ (apply(), the
 *        models' correct functions) and counted over a flight.
 */
#pragma once

namespace strapgrav {

/**
 * @brief Bits returned by every calibration correction (apply(), the
 *        models' correct functions): what the correction could not do exactly.
 */
enum CorrectionFlag : unsigned {
  kCorrectionTemperatureClamped = 1u,  ///< temperature outside the calibrated range: edge value used
  kCorrectionNoTemperature = 2u,       ///< the sample has no temperature: middle of the range used
  kCorrectionAttitudeClamped = 4u,     ///< roll or pitch outside the table: edge value used
  kCorrectionReadingClamped = 8u,      ///< sensor reading (S) outside the table: edge value used
  kCorrectionUncovered = 16u,          ///< a table node without nearby lab samples (filled) was used
};

}  // namespace strapgrav
