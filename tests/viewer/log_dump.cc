// Test helper: prints what log.ttlog records, as JSON, for the browser tests to check the page
// against the run itself (not against the page's own data): per trial its index, whether it
// has a trace, its metrics, and every recorded contact (exact time, surface, position) and
// racket sample.
//
// usage: viewer_log_dump LOG    exit 0; 2 if the log cannot be read
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/recorder.h"
#include "messages.pb.h"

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
  std::string out = "{\"trials\":[";
  bool first = true;
  for (const auto& rec : lr.records) {
    if (!rec.has_trial()) continue;
    const auto& t = rec.trial();
    out += first ? "" : ",";
    first = false;
    out += "{\"i\":" + std::to_string(t.index()) +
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
             num(r.y()) + "," + num(r.z()) + "]";
    }
    out += "]}";
  }
  out += "]}\n";
  std::fputs(out.c_str(), stdout);
  return 0;
}
