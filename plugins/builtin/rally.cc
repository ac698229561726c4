#include "plugins/builtin/rally.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace ttsim::plugins {

Rally::Rally(const PluginArgs& args) : Component(args.spec.name()) {
  std::istringstream in(args.spec.config());
  std::string kv;
  while (in >> kv) {
    const auto eq = kv.find('=');
    const std::string k = kv.substr(0, eq);
    char* end = nullptr;
    const char* v = eq == std::string::npos ? "" : kv.c_str() + eq + 1;
    const double d = std::strtod(v, &end);
    if (k != "good_shot_m" || end == v || *end != '\0' || !(d > 0.0) || !std::isfinite(d)) {
      throw std::invalid_argument("plugin '" + name() + "': config '" + kv +
                                  "': expected good_shot_m=D with a distance D > 0 [m]");
    }
    good_shot_m_ = d;
  }
}

void Rally::onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
  // The referee (a world component) has judged the trial before plugins see the record.
  const bool returned = record.outcome() == proto::RETURNED_ON;
  length_ = returned ? length_ + 1 : 0;
  const bool opponent_returns = returned && record.landing_error_m() <= good_shot_m_;
  ctx.reportMetric("length", static_cast<double>(length_));
  ctx.reportMetric("opponent_returned", opponent_returns ? 1.0 : 0.0);
  if (!opponent_returns) {
    ++rallies_;
    length_ = 0;  // the next ball is a new serve
  }
  ctx.reportMetric("rallies", static_cast<double>(rallies_));
}

std::string Rally::saveState() const {
  std::string b(16, '\0');
  std::memcpy(&b[0], &length_, 8);
  std::memcpy(&b[8], &rallies_, 8);
  return b;
}

void Rally::loadState(const std::string& bytes) {
  if (bytes.size() != 16) throw std::runtime_error("rally " + name() + ": state: expected 16 bytes");
  std::memcpy(&length_, bytes.data(), 8);
  std::memcpy(&rallies_, bytes.data() + 8, 8);
}

}  // namespace ttsim::plugins
