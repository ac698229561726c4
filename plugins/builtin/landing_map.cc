#include "plugins/builtin/landing_map.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "messages.pb.h"

namespace ttsim::plugins {

LandingMap::LandingMap(const PluginArgs& args)
    : Component(args.spec.name()), spec_(args.spec),
      geo_(models::worldTable(args.scenario.world())) {
  std::istringstream in(spec_.config());
  std::string kv;
  while (in >> kv) {
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq);
    const int v = eq == std::string::npos ? 0 : std::atoi(kv.c_str() + eq + 1);
    if ((k != "cells_x" && k != "cells_y") || v < 1 || v > 1000) {
      throw std::runtime_error("plugin '" + name() + "': config '" + kv +
                               "': expected cells_x=N or cells_y=N with 1 <= N <= 1000");
    }
    (k == "cells_x" ? cells_x_ : cells_y_) = v;
  }
  hist_.assign(static_cast<std::size_t>(cells_x_ * cells_y_), 0);
}

void LandingMap::declare(Wiring& w) {
  const TimeNs latency = spec_.has_latency_s() ? secondsToNs(spec_.latency_s()) : 0;
  for (const auto& topic : spec_.subscribe()) {
    w.subscribe<proto::BallContact>(topic, latency,
                                    [this](EngineContext&, const proto::BallContact& c) {
                                      if (seen_ || c.surface() != proto::TABLE_ROBOT_SIDE) return;
                                      seen_ = true;
                                      x_ = c.px();
                                      y_ = c.py();
                                    });
  }
}

void LandingMap::onTrialStart(EngineContext&) { seen_ = false; }

void LandingMap::onTrialEnd(EngineContext& ctx, proto::TrialRecord&) {
  if (seen_) {
    const double fx = (x_ + 0.5 * geo_.width_m) / geo_.width_m;
    const double fy = (y_ - geo_.y_net_m) / (geo_.y_near_m - geo_.y_net_m);
    const int ix = std::min(cells_x_ - 1, std::max(0, static_cast<int>(std::floor(fx * cells_x_))));
    const int iy = std::min(cells_y_ - 1, std::max(0, static_cast<int>(std::floor(fy * cells_y_))));
    ++hist_[static_cast<std::size_t>(iy * cells_x_ + ix)];
    ++n_;
    sum_x_ += x_;
    sum_y_ += y_;
    ctx.reportMetric("bounce_x_m", x_);
    ctx.reportMetric("bounce_y_m", y_);
  }
  std::size_t covered = 0;
  for (auto h : hist_) covered += h > 0;
  ctx.reportMetric("mean_bounce_x_m", n_ ? sum_x_ / static_cast<double>(n_) : 0.0);
  ctx.reportMetric("mean_bounce_y_m", n_ ? sum_y_ / static_cast<double>(n_) : 0.0);
  ctx.reportMetric("coverage", static_cast<double>(covered) / static_cast<double>(hist_.size()));
}

// State: n, sum_x, sum_y, then the histogram, as fixed-width little-endian fields.
std::string LandingMap::saveState() const {
  std::string s;
  auto put = [&](const void* p, std::size_t k) { s.append(static_cast<const char*>(p), k); };
  put(&n_, 8);
  put(&sum_x_, 8);
  put(&sum_y_, 8);
  for (auto h : hist_) put(&h, 4);
  return s;
}

void LandingMap::loadState(const std::string& b) {
  if (b.size() != 24 + 4 * hist_.size()) {
    throw std::runtime_error("plugin '" + name() + "': saved state has " +
                             std::to_string(b.size()) + " bytes, expected " +
                             std::to_string(24 + 4 * hist_.size()));
  }
  std::memcpy(&n_, b.data(), 8);
  std::memcpy(&sum_x_, b.data() + 8, 8);
  std::memcpy(&sum_y_, b.data() + 16, 8);
  std::memcpy(hist_.data(), b.data() + 24, 4 * hist_.size());
}

}  // namespace ttsim::plugins
