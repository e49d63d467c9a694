/**
 * @file progress_bar.hpp
 * @brief A progress bar on the terminal (stderr), silent when stderr is not a
 *        terminal or --quiet was given.
 *
 * Machine-readable progress: when the environment variable
 * `STRAPGRAV_PROGRESS_FD` names an open file descriptor (the service's job
 * runner passes a pipe), every update is also written there as one line
 * `progress FRACTION[ STAGE]` (at most every 100 ms, and always the final
 * 1), whatever the terminal and --quiet.
 */
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace strapgrav::cli {

/// Progress bar for long subcommands.
class ProgressBar {
 public:
  /// @param label shown before the bar; @param quiet true silences it
  ProgressBar(std::string label, bool quiet)
      : label_(std::move(label)), on_(!quiet && isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {
    if (const char* fd = std::getenv("STRAPGRAV_PROGRESS_FD"); fd != nullptr && *fd != '\0') {
      char* end = nullptr;
      const long v = std::strtol(fd, &end, 10);
      if (end != nullptr && *end == '\0' && v > 2 && v < 1024) machine_fd_ = static_cast<int>(v);
    }
  }
  ~ProgressBar() { done(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Shows the fraction done (0 … 1), at most every 100 ms, with the stage
  /// name (if any) on the machine-readable channel.
  void update(double fraction, const std::string& stage) {
    report(fraction, stage);
    update_bar(fraction);
  }
  /// Shows the fraction done (0 … 1), at most every 100 ms.
  void update(double fraction) { update(fraction, std::string()); }

 private:
  /// Writes `progress F[ STAGE]` to the machine-readable descriptor.
  void report(double fraction, const std::string& stage) {
    if (machine_fd_ < 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (fraction < 1.0 && stage == last_stage_ && now - last_report_ < std::chrono::milliseconds(100)) return;
    last_report_ = now;
    last_stage_ = stage;
    char line[160];
    const int n = std::snprintf(line, sizeof line, "progress %.6f%s%.100s\n", fraction,
                                stage.empty() ? "" : " ", stage.c_str());
    if (n > 0 && ::write(machine_fd_, line, static_cast<std::size_t>(n)) < 0) machine_fd_ = -1;
  }

  void update_bar(double fraction) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const int width = 40;
    const int fill = static_cast<int>(fraction * width + 0.5);
    const double el = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r%s [%.*s%*s] %5.1f%% %6.1fs", label_.c_str(), fill,
                 "########################################", width - fill, "", 100.0 * fraction, el);
    std::fflush(stderr);
    shown_ = true;
  }

 public:
  /// Ends the bar line.
  void done() {
    if (on_ && shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  std::string label_;
  bool on_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_{};
  int machine_fd_ = -1;  // STRAPGRAV_PROGRESS_FD, −1 when off
  std::string last_stage_;
  std::chrono::steady_clock::time_point last_report_{};
};

}  // namespace strapgrav::cli
