#include "engine/progress.h"

#include <cmath>

namespace ttsim {

ProgressBar::ProgressBar(std::FILE* out, bool enabled, std::string label)
    : out_(out), enabled_(enabled), label_(std::move(label)),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

std::string ProgressBar::render(const std::string& label, std::uint64_t done,
                                std::uint64_t total, double elapsed_s, int width) {
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int fill = static_cast<int>(std::floor(frac * width));
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(static_cast<std::size_t>(width), '.');
  const double rate = elapsed_s > 0 ? static_cast<double>(done) / elapsed_s : 0.0;
  char buf[256];
  if (rate > 0 && done < total) {
    const double eta = static_cast<double>(total - done) / rate;
    std::snprintf(buf, sizeof buf, "%s [%s] %llu/%llu  %.1f trials/s  ETA %.0fs", label.c_str(),
                  bar.c_str(), static_cast<unsigned long long>(done),
                  static_cast<unsigned long long>(total), rate, eta);
  } else {
    std::snprintf(buf, sizeof buf, "%s [%s] %llu/%llu  %.1f trials/s", label.c_str(), bar.c_str(),
                  static_cast<unsigned long long>(done), static_cast<unsigned long long>(total),
                  rate);
  }
  return buf;
}

void ProgressBar::update(std::uint64_t done, std::uint64_t total) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mu_);
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double el = std::chrono::duration<double>(now - start_).count();
  std::fprintf(out_, "\r%s\x1b[K", render(label_, done, total, el, 30).c_str());
  std::fflush(out_);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (!enabled_ || !drawn_) return;
  std::lock_guard<std::mutex> lock(mu_);
  std::fputc('\n', out_);
  std::fflush(out_);
}

}  // namespace ttsim
