/**
 * @file filter_statistics.hpp
 * @brief The counters of a gravity-filter run (samples, updates, rejections,
 *        smoother storage).
 */
#pragma once

#include <cstddef>

namespace strapgrav {

/// Counters of a filter run.
struct FilterStatistics {
  std::size_t imu_samples = 0;          ///< IMU samples processed
  std::size_t split_samples = 0;        ///< samples split at a GNSS epoch
  std::size_t covariance_epochs = 0;    ///< covariance propagations
  std::size_t position_updates = 0;     ///< accepted GNSS position updates
  std::size_t velocity_updates = 0;     ///< accepted GNSS velocity updates
  std::size_t zupt_updates = 0;         ///< accepted zero-velocity updates
  std::size_t zaru_updates = 0;         ///< accepted zero-rate updates
  std::size_t gravity_reference_updates = 0;  ///< accepted gravity-reference updates
  std::size_t rejected = 0;             ///< gated-out updates (see rejected())
  std::size_t gate_recoveries = 0;      ///< updates applied inflated after a run of rejections
  std::size_t unused_fixes = 0;         ///< fixes after the last IMU sample
  std::size_t stored_epochs = 0;        ///< epochs stored for the smoother
  std::size_t spilled_epochs = 0;       ///< of which spilled to disk
  std::size_t smoother_buffer_bytes = 0;///< memory of the smoother's record buffer
};

}  // namespace strapgrav
