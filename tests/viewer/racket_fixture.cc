// Test fixture for the replay's racket path, besides the arm's real one: copies a run folder
// and, in its log, gives the first traced trial the arm did not strike a synthetic racket path
// (replacing its resting-arm samples). The racket follows
// the ball's own samples, plus a sample exactly at the first contact, which becomes a RACKET
// contact. Every trial also gets a metric "fixture.primitive" (trial index mod 3), as a learning
// agent would record the primitive it used. The browser test then checks that the page puts
// racket and ball together at that contact's time and colours the map and counts usage by
// primitive. Test data only: never a run's output.
//
// usage: viewer_racket_fixture IN_DIR OUT_DIR    exit 0; 2 on a bad IN_DIR
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/recorder.h"
#include "messages.pb.h"

namespace {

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
    std::fprintf(stderr, "usage: viewer_racket_fixture IN_DIR OUT_DIR\n");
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
  bool done = false;
  for (auto rec : lr.records) {
    if (rec.has_trial()) {
      auto* m = rec.mutable_trial()->add_metric();
      m->set_name("fixture.primitive");
      m->set_value(static_cast<double>(rec.trial().index() % 3));
    }
    bool struck = false;  // the arm really hit this ball: leave its trial as it is
    for (const auto& c : rec.trial().trace().contact()) struck |= c.surface() == ttsim::proto::RACKET;
    if (!done && rec.has_trial() && rec.trial().has_trace() &&
        rec.trial().trace().contact_size() > 0 && !struck) {
      auto* tr = rec.mutable_trial()->mutable_trace();
      tr->clear_racket();  // the resting arm's samples give way to the synthetic path
      auto* c = tr->mutable_contact(0);
      c->set_surface(ttsim::proto::RACKET);
      // Racket samples at the ball's sample times, and one at the contact, in time order.
      bool placed = false;
      auto add = [&](double t, double x, double y, double z) {
        auto* r = tr->add_racket();
        r->set_t_s(t);
        r->set_x(x);
        r->set_y(y);
        r->set_z(z);
        r->set_nx(0.0);
        r->set_ny(1.0);
        r->set_nz(0.0);
      };
      for (const auto& b : tr->ball()) {
        if (!placed && b.t_s() >= c->t_s()) {
          if (b.t_s() > c->t_s()) add(c->t_s(), c->px(), c->py(), c->pz());
          placed = true;
          if (b.t_s() == c->t_s()) {
            add(c->t_s(), c->px(), c->py(), c->pz());
            continue;
          }
        }
        add(b.t_s(), b.x(), b.y(), b.z());
      }
      if (!placed) add(c->t_s(), c->px(), c->py(), c->pz());
      done = true;
    }
    w.append(rec);
  }
  if (!done) {
    std::fprintf(stderr, "%s/log.ttlog: no traced trial with a contact\n", in.c_str());
    return 2;
  }
  return 0;
}
