// Minimal SVG line plots for the study outputs: polylines, axes with ticks, labels, a legend.
// No external plotting library; deterministic text output (fixed number formatting).
#pragma once

#include <string>
#include <vector>

namespace ttsim::primitives {

class SvgPlot {
 public:
  SvgPlot(std::string title, std::string x_label, std::string y_label);

  // One polyline; xs and ys of equal size >= 2. dashed for references (e.g. the demonstration).
  // \throws std::invalid_argument on size mismatch.
  void addSeries(std::string name, std::vector<double> xs, std::vector<double> ys, bool dashed = false);
  // A marker (small circle) with a legend entry, e.g. the desired final state.
  void addPoint(std::string name, double x, double y);

  std::string render(int width_px = 720, int height_px = 440) const;
  // \throws std::runtime_error on I/O failure.
  void write(const std::string& path) const;

 private:
  struct Series {
    std::string name;
    std::vector<double> xs, ys;
    bool dashed = false;
    bool point = false;
  };
  std::string title_, x_label_, y_label_;
  std::vector<Series> series_;
};

}  // namespace ttsim::primitives
