// A terminal progress bar with trials/s and ETA; silent when the stream is not a TTY.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

namespace ttsim {

class ProgressBar {
 public:
  /// `enabled` is normally isatty(stdout).
  ProgressBar(std::FILE* out, bool enabled, std::string label);
  /// Thread-safe; redraws at most every 100 ms (and always at done == total).
  void update(std::uint64_t done, std::uint64_t total);
  void finish();

  /// The text of one frame (exposed for tests).
  static std::string render(const std::string& label, std::uint64_t done, std::uint64_t total,
                            double elapsed_s, int width);

 private:
  std::FILE* out_;
  bool enabled_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drawn_ = false;
  std::mutex mu_;
};

}  // namespace ttsim
