/**
 * @file process_runner.hpp
 * @brief The job runner of `serve` and `worker`: runs `strapgrav process` on
 *        a job's stored inputs in a child process and returns its products.
 *
 * For each attempt: the flight's complete IMU and GNSS uploads are written
 * to the attempt's scratch directory, with the job config (lever arm and
 * reference gravity filled in from the campaign and flight when the config
 * does not give them; g_mgal references converted to dg_mgal with WGS84
 * normal gravity) and the calibration document. The child
 * (`<this executable> process --imu … --gnss … --config … [--calibration …]
 * --out …`) runs in its own process group, dies with the worker
 * (PR_SET_PDEATHSIG) and is killed when the job must stop. A non-zero exit
 * fails the job permanently with the child's last line of output; death by
 * a signal is retried.
 */
#pragma once

#include <filesystem>

#include "server/service/job_runner.hpp"

namespace strapgrav::server {

/// Options of the process runner.
struct ProcessRunnerOptions {
  std::filesystem::path executable;  ///< strapgrav executable (default: this one, /proc/self/exe)
};

/// Makes the runner (see the file comment).
JobRunner make_process_runner(ProcessRunnerOptions options = {});

}  // namespace strapgrav::server
