/**
 * @file test_runner.hpp
 * @brief A job runner for the integration tests only: it reads the job's
 *        IMU upload (to prove the inputs are reachable), runs for the time
 *        the job config asks ("test_duration_s"), reporting progress and
 *        honouring stop requests, and writes a small gravity product.
 *        Each run appends "job attempt pid" to the file given (if any), so
 *        tests can count executions across processes. Config keys:
 *        test_duration_s, rows (gravity rows), fail, closure_mgal.
 */
#pragma once

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "db/uploads.hpp"
#include "server/service/job_runner.hpp"

namespace strapgrav::testing {

/// Makes the test runner; `runs_file` (may be empty) logs each execution.
inline server::JobRunner make_test_runner(std::string runs_file = {}) {
  return [runs_file](server::JobContext& ctx) -> db::JobResults {
    const auto cfg = nlohmann::json::parse(ctx.job().config_json);
    const double duration = cfg.value("test_duration_s", 0.2);
    const int rows = cfg.value("rows", 50);
    if (!runs_file.empty()) {
      std::ofstream(runs_file, std::ios::app)
          << ctx.job().fence.job_id << " " << ctx.job().fence.attempt << " " << ::getpid() << "\n";
    }
    if (cfg.value("fail", false)) throw server::PermanentJobError("asked to fail");
    std::size_t imu_bytes = 0;
    if (ctx.job().flight_id) {
      auto c = ctx.pool().acquire();
      if (auto u = db::find_upload(*c, *ctx.job().flight_id, "imu", "complete")) {
        db::ChunkReader reader(*c, u->id);
        std::istream in(&reader);
        char buf[65536];
        while (in.read(buf, sizeof buf) || in.gcount() > 0) imu_bytes += static_cast<std::size_t>(in.gcount());
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      ctx.check_stop();
      double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (el >= duration) break;
      ctx.progress("integrating", el / duration);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    db::JobResults r;
    r.gravity_csv = ctx.work_dir() / "gravity.csv";
    std::ofstream g(r.gravity_csv);
    g << "time_s,lat_deg,lon_deg,h_m,line,dgn_mgal,dge_mgal,dgd_mgal,sdgn_mgal,sdge_mgal,sdgd_mgal,extra\n";
    g << std::setprecision(17);
    for (int i = 0; i < rows; ++i)
      g << 1000.0 + i * 0.5 << "," << 50.0 + i * 1e-5 << "," << 10.0 << "," << 1500.25 << ","
        << (i < rows / 2 ? "L1" : "") << "," << 0.1 * i << "," << -0.2 << "," << 12.5 + 0.01 * i << ",1,1,0.5,x\n";
    g.close();
    r.closure_json = nlohmann::json{{"pre", {{"t0", 0}, {"t1", 60}, {"dgd_mgal", 0.1}}},
                                    {"post", {{"t0", 3600}, {"t1", 3660}, {"dgd_mgal", 0.6}}},
                                    {"closure_mgal", cfg.value("closure_mgal", 0.5)},
                                    {"duration_h", 1.0},
                                    {"drift_mgal_per_h", 0.5},
                                    {"sensor_temp_min_c", 20.5},
                                    {"sensor_temp_max_c", 31.0},
                                    {"imu_bytes", imu_bytes}}
                         .dump();
    r.lines_json = R"({"lines":[{"id":"L1"}]})";
    r.report = "test runner";
    // What `process --report` writes, in miniature: the report route serves it.
    r.report_html = "<!DOCTYPE html><html><head><title>test runner</title></head><body><svg></svg></body></html>";
    return r;
  };
}

}  // namespace strapgrav::testing
