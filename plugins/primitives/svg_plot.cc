#include "plugins/primitives/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace ttsim::primitives {

namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

std::string tickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// "Nice" tick step for a range (1, 2, 5 × 10^k), about 6 ticks.
double tickStep(double lo, double hi) {
  const double raw = (hi - lo) / 6.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

}  // namespace

SvgPlot::SvgPlot(std::string title, std::string x_label, std::string y_label)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)) {}

void SvgPlot::addSeries(std::string name, std::vector<double> xs, std::vector<double> ys, bool dashed) {
  if (xs.size() != ys.size() || xs.size() < 2) {
    throw std::invalid_argument("SvgPlot series '" + name + "': expected equal sizes >= 2, got " +
                                std::to_string(xs.size()) + " and " + std::to_string(ys.size()));
  }
  series_.push_back({std::move(name), std::move(xs), std::move(ys), dashed, false});
}

void SvgPlot::addPoint(std::string name, double x, double y) {
  series_.push_back({std::move(name), {x}, {y}, false, true});
}

std::string SvgPlot::render(int width_px, int height_px) const {
  const double left = 80, right = 190, top = 40, bottom = 60;
  const double pw = width_px - left - right, ph = height_px - top - bottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series_) {
    for (size_t i = 0; i < s.xs.size(); ++i) {
      if (!std::isfinite(s.xs[i]) || !std::isfinite(s.ys[i])) continue;
      x0 = std::min(x0, s.xs[i]); x1 = std::max(x1, s.xs[i]);
      y0 = std::min(y0, s.ys[i]); y1 = std::max(y1, s.ys[i]);
    }
  }
  if (!(x1 > x0)) { x0 = 0.0; x1 = 1.0; }
  if (!(y1 > y0)) { y0 -= 1.0; y1 += 1.0; }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad; y1 += pad;
  auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return top + (y1 - y) / (y1 - y0) * ph; };

  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px << "\" height=\"" << height_px
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << num(left + pw / 2) << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
    << escape(title_) << "</text>\n";
  // Axes, grid and ticks.
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(pw) << "\" height=\""
    << num(ph) << "\" fill=\"none\" stroke=\"black\"/>\n";
  const double xs = tickStep(x0, x1), ys = tickStep(y0, y1);
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9 * xs; v += xs) {
    o << "<line x1=\"" << num(X(v)) << "\" y1=\"" << num(top) << "\" x2=\"" << num(X(v)) << "\" y2=\""
      << num(top + ph) << "\" stroke=\"#e0e0e0\"/>\n";
    o << "<text x=\"" << num(X(v)) << "\" y=\"" << num(top + ph + 16) << "\" text-anchor=\"middle\">"
      << tickLabel(v) << "</text>\n";
  }
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9 * ys; v += ys) {
    o << "<line x1=\"" << num(left) << "\" y1=\"" << num(Y(v)) << "\" x2=\"" << num(left + pw) << "\" y2=\""
      << num(Y(v)) << "\" stroke=\"#e0e0e0\"/>\n";
    o << "<text x=\"" << num(left - 6) << "\" y=\"" << num(Y(v) + 4) << "\" text-anchor=\"end\">"
      << tickLabel(v) << "</text>\n";
  }
  o << "<text x=\"" << num(left + pw / 2) << "\" y=\"" << num(height_px - 18.0)
    << "\" text-anchor=\"middle\">" << escape(x_label_) << "</text>\n";
  o << "<text transform=\"translate(18," << num(top + ph / 2) << ") rotate(-90)\" text-anchor=\"middle\">"
    << escape(y_label_) << "</text>\n";
  // Data and legend.
  int c = 0;
  double ly = top + 10;
  for (const auto& s : series_) {
    const char* colour = kColours[c++ % 7];
    if (s.point) {
      o << "<circle cx=\"" << num(X(s.xs[0])) << "\" cy=\"" << num(Y(s.ys[0])) << "\" r=\"4\" fill=\""
        << colour << "\"/>\n";
    } else {
      o << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"1.6\""
        << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << " points=\"";
      for (size_t i = 0; i < s.xs.size(); ++i) {
        if (!std::isfinite(s.ys[i])) continue;
        o << num(X(s.xs[i])) << "," << num(Y(s.ys[i])) << " ";
      }
      o << "\"/>\n";
    }
    const double lx = left + pw + 12;
    o << "<line x1=\"" << num(lx) << "\" y1=\"" << num(ly) << "\" x2=\"" << num(lx + 24) << "\" y2=\"" << num(ly)
      << "\" stroke=\"" << colour << "\" stroke-width=\"2\"" << (s.dashed ? " stroke-dasharray=\"6,4\"" : "")
      << "/>\n";
    o << "<text x=\"" << num(lx + 30) << "\" y=\"" << num(ly + 4) << "\">" << escape(s.name) << "</text>\n";
    ly += 18;
  }
  o << "</svg>\n";
  return o.str();
}

void SvgPlot::write(const std::string& path) const {
  std::ofstream os(path);
  if (!os) throw std::runtime_error(path + ": cannot open for writing");
  os << render();
  if (!os) throw std::runtime_error(path + ": write failed");
}

}  // namespace ttsim::primitives
