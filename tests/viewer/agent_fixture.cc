// Test fixture for the report's learning-agent sections (Fig. 10 maps, primitive usage,
// pruning, CrKR): copies a run folder and, through the engine's log writer, gives every trial
// of its log the AgentTrialRecord (and the "<agent>.primitive" / "<agent>.pruned" metrics) a
// MoMP agent with a CrKR layer would write. Test data only, never a run's output: the
// browser test checks the page against these records (via viewer_log_dump), not against
// numbers of its own.
//
// What each trial gets, deterministically from the trial itself:
//   - the hitting point: where the ball met the racket (the trace's first RACKET contact);
//     a trial without one records executed = false and no hitting point;
//   - a library of kLibrary primitives; the dominant one is the active primitive at
//     (5 · index) mod (active count), mixed with its two successors (coefficients 0.6, 0.3,
//     0.1); after every 5th trial the least-used active primitive is pruned;
//   - the CrKR cost: the smallest ball–racket distance over the trace's samples.
//
// usage: viewer_agent_fixture IN_DIR OUT_DIR    exit 0; 2 on a bad IN_DIR
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "engine/recorder.h"
#include "messages.pb.h"

namespace {

constexpr unsigned kLibrary = 12;
constexpr const char* kAgent = "fixture_agent";

bool copyFile(const std::string& from, const std::string& to) {
  std::ifstream in(from, std::ios::binary);
  std::ofstream out(to, std::ios::binary);
  if (!in || !out) return false;
  out << in.rdbuf();
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: viewer_agent_fixture IN_DIR OUT_DIR\n");
    return 2;
  }
  const std::string in = argv[1], out = argv[2];
  ::mkdir(out.c_str(), 0755);
  for (const char* f : {"summary.json", "manifest.json", "trials.csv"}) {
    if (!copyFile(in + "/" + f, out + "/" + f)) {
      std::fprintf(stderr, "%s/%s: cannot copy\n", in.c_str(), f);
      return 2;
    }
  }
  ttsim::LogReadResult lr;
  try {
    lr = ttsim::readLog(in + "/log.ttlog");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  auto w = ttsim::LogWriter::create(out + "/log.ttlog");
  std::vector<unsigned> active;
  for (unsigned i = 0; i < kLibrary; ++i) active.push_back(i);
  std::map<unsigned, unsigned> used;
  std::string first_phase;
  unsigned trials = 0;
  for (auto rec : lr.records) {
    if (!rec.has_trial()) {
      w.append(rec);
      continue;
    }
    auto& t = *rec.mutable_trial();
    if (first_phase.empty()) first_phase = t.phase();
    auto& a = *t.mutable_agent();
    a.set_mode(t.phase() == first_phase ? "mix" : "best");
    a.set_library_size(kLibrary);
    const ttsim::proto::BallContact* hit = nullptr;
    for (const auto& c : t.trace().contact()) {
      if (c.surface() == ttsim::proto::RACKET) {
        hit = &c;
        break;
      }
    }
    if (hit) {
      a.set_executed(true);
      a.add_hit_position_m(hit->px());
      a.add_hit_position_m(hit->py());
      a.add_hit_position_m(hit->pz());
      a.add_hit_velocity_mps(hit->vx_in());
      a.add_hit_velocity_mps(hit->vy_in());
      a.add_hit_velocity_mps(hit->vz_in());
      a.set_hit_t_s(hit->t_s());
      const unsigned n = static_cast<unsigned>(active.size());
      const unsigned k = (5 * t.index()) % n;
      const double coef[3] = {0.6, 0.3, 0.1};
      double sq = 0;
      for (unsigned j = 0; j < 3; ++j) {
        a.add_primitive(active[(k + j) % n]);
        a.add_coefficient(coef[j]);
        sq += coef[j] * coef[j];
      }
      a.set_mixed(3);
      a.set_effective_mixed(1.0 / sq);
      a.set_dominant(active[k]);
      ++used[active[k]];
    } else {
      a.set_executed(false);
      a.set_refused("no racket contact in this trial's trace");
    }
    a.set_reward(t.reward());
    a.set_learned(t.phase() == first_phase && hit);
    if (t.index() % 5 == 4 && active.size() > 1) {
      // Prune the least-used active primitive (the highest id among equals).
      auto least = std::min_element(active.begin(), active.end(), [&](unsigned x, unsigned y) {
        return used[x] < used[y] || (used[x] == used[y] && x > y);
      });
      a.add_pruned_now(*least);
      active.erase(least);
    }
    a.set_active_primitives(static_cast<unsigned>(active.size()));
    // CrKR's cost: the closest the ball came to the racket centre at the trace's samples
    // (ball and racket sampled at the same instants).
    double best = std::numeric_limits<double>::infinity();
    const auto& tr = t.trace();
    std::map<double, const ttsim::proto::TraceRacket*> racket_at;
    for (const auto& r : tr.racket()) racket_at[r.t_s()] = &r;
    for (const auto& b : tr.ball()) {
      const auto it = racket_at.find(b.t_s());
      if (it == racket_at.end()) continue;
      const auto& r = *it->second;
      best = std::min(best, std::hypot(b.x() - r.x(), b.y() - r.y(), b.z() - r.z()));
    }
    if (std::isfinite(best)) {
      a.set_ball_racket_distance_m(best);
      a.set_crkr_cost(best);
      a.add_crkr_state(t.has_serve_landing_m() ? t.serve_landing_m().x() : 0.0);
      a.add_crkr_delta(0.0);
      a.set_crkr_variance(1.0 / (1.0 + t.index()));
    }
    ttsim::proto::Metric* m = nullptr;
    if (a.has_dominant()) {
      m = t.add_metric();
      m->set_name(std::string(kAgent) + ".primitive");
      m->set_value(static_cast<double>(a.dominant()));
    }
    m = t.add_metric();
    m->set_name(std::string(kAgent) + ".pruned");
    m->set_value(static_cast<double>(kLibrary - active.size()));
    w.append(rec);
    ++trials;
  }
  if (!trials) {
    std::fprintf(stderr, "%s/log.ttlog: no trial records\n", in.c_str());
    return 2;
  }
  return 0;
}
