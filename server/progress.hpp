/**
 * @file progress.hpp
 * @brief A progress bar on the terminal (stderr), silent when stderr is not a
 *        terminal or --quiet was given.
 */
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace strapgrav::cli {

/// Progress bar for long subcommands.
class ProgressBar {
 public:
  /// @param label shown before the bar; @param quiet true silences it
  ProgressBar(std::string label, bool quiet)
      : label_(std::move(label)), on_(!quiet && isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { done(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Shows the fraction done (0 … 1), at most every 100 ms.
  void update(double fraction) {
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
};

}  // namespace strapgrav::cli
