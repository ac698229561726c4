// Test helper: prints what log.ttlog records, as JSON, for the browser tests to check the page
// against the run itself (not against the page's own data): per trial its index, whether it
// has a trace, its metrics, every recorded contact (exact time, surface, position), every
// racket sample with the racket centre that arm::DhChain (the simulator's kinematics) puts at
// the sample's joint angles, and the learning agent's record (AgentTrialRecord) if any.
//
// usage: viewer_log_dump LOG    exit 0; 2 if the log cannot be read
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/recorder.h"
#include "messages.pb.h"
#include "models/arm/arm_params.h"
#include "models/arm/table_guard.h"

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: viewer_log_dump LOG\n");
    return 2;
  }
  ttsim::LogReadResult lr;
  try {
    lr = ttsim::readLog(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  const auto& params = ttsim::arm::wam7wParams();
  const ttsim::arm::DhChain chain(params);
  const Eigen::Vector3d c_7(params.racket().center_in_flange_m().x(),
                            params.racket().center_in_flange_m().y(),
                            params.racket().center_in_flange_m().z());
  std::string out = "{\"trials\":[";
  bool first = true;
  for (const auto& rec : lr.records) {
    if (!rec.has_trial()) continue;
    const auto& t = rec.trial();
    out += first ? "" : ",";
    first = false;
    out += "{\"i\":" + std::to_string(t.index()) + ",\"phase\":\"" + t.phase() + "\"" +
           ",\"traced\":" + (t.has_trace() ? "true" : "false") +
           ",\"samples\":" + std::to_string(t.trace().ball_size()) + ",\"contact\":[";
    for (int k = 0; k < t.trace().contact_size(); ++k) {
      const auto& c = t.trace().contact(k);
      out += (k ? "," : "") + std::string("{\"t\":") + num(c.t_s()) + ",\"surface\":\"" +
             ttsim::proto::Surface_Name(c.surface()) + "\",\"p\":[" + num(c.px()) + "," +
             num(c.py()) + "," + num(c.pz()) + "]}";
    }
    out += "],\"metric\":{";
    for (int k = 0; k < t.metric_size(); ++k) {
      out += (k ? "," : "") + std::string("\"") + t.metric(k).name() +
             "\":" + num(t.metric(k).value());
    }
    out += "},\"racket\":[";
    for (int k = 0; k < t.trace().racket_size(); ++k) {
      const auto& r = t.trace().racket(k);
      out += (k ? "," : "") + std::string("[") + num(r.t_s()) + "," + num(r.x()) + "," +
             num(r.y()) + "," + num(r.z());
      if (r.q_size() == 7) {
        Eigen::Matrix<double, 7, 1> q;
        for (int j = 0; j < 7; ++j) q[j] = r.q(j);
        std::array<Eigen::Isometry3d, 8> X;
        chain.frames(q, X);
        const Eigen::Vector3d e = X[7] * c_7;
        out += "," + num(e.x()) + "," + num(e.y()) + "," + num(e.z());
      }
      out += "]";
    }
    out += "]";
    if (t.has_agent()) {
      const auto& a = t.agent();
      out += ",\"agent\":{\"hit\":";
      out += a.hit_position_m_size() == 3 ? "[" + num(a.hit_position_m(0)) + "," +
                                                num(a.hit_position_m(1)) + "," +
                                                num(a.hit_position_m(2)) + "]"
                                          : std::string("null");
      out += ",\"dominant\":" + (a.has_dominant() ? std::to_string(a.dominant()) : "null");
      out += ",\"active\":" +
             (a.has_active_primitives() ? std::to_string(a.active_primitives()) : "null");
      out += ",\"library_size\":" +
             (a.has_library_size() ? std::to_string(a.library_size()) : "null");
      out += ",\"pruned_now\":" + std::to_string(a.pruned_now_size());
      out += ",\"distance_m\":" +
             (a.has_ball_racket_distance_m() ? num(a.ball_racket_distance_m()) : "null");
      out += ",\"crkr_cost\":" + (a.has_crkr_cost() ? num(a.crkr_cost()) : "null") + "}";
    }
    out += ",\"outcome\":\"" + ttsim::proto::Outcome_Name(t.outcome()) + "\"}";
  }
  out += "]}\n";
  std::fputs(out.c_str(), stdout);
  return 0;
}
