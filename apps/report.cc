#include "apps/report.h"

#include "models/arm/arm_params.h"
#include "models/world/launcher.h"

#include <dirent.h>
#include <google/protobuf/util/json_util.h>
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "apps/builder.h"
#include "engine/recorder.h"
#include "engine/scenario.h"
#include "log.pb.h"
#include "messages.pb.h"
#include "primitives.pb.h"

namespace ttsim::app {
namespace assets {
// viewer/build.mjs writes these into the build tree (report_assets.cc).
extern const char* const kReportScript;
extern const std::size_t kReportScriptSize;
extern const char* const kReportStyle;
extern const std::size_t kReportStyleSize;
extern const char* const kReportTemplate;
extern const std::size_t kReportTemplateSize;
}  // namespace assets

namespace {

// Moving-average window of the learning curves [trials].
constexpr int kCurveWindow = 10;
// CSV tables of a primitive study longer than this show their first rows only.
constexpr std::size_t kMaxCsvRows = 40;

// ---------------------------------------------------------------------------------------------
// Files

bool isFile(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool isDir(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReportInputError(path + ": cannot read (missing or not readable)");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

template <typename Message>
Message readJson(const std::string& path) {
  Message m;
  google::protobuf::util::JsonParseOptions o;
  o.ignore_unknown_fields = true;  // a newer writer may add fields; the report needs only some
  const auto st = google::protobuf::util::JsonStringToMessage(readFile(path), &m, o);
  if (!st.ok()) {
    throw ReportInputError(path + ": not a valid " + m.GetDescriptor()->full_name() +
                           " JSON file: " + std::string(st.message()));
  }
  return m;
}

// seed-<N> subfolders, by N.
std::vector<std::pair<std::uint64_t, std::string>> seedDirs(const std::string& dir) {
  std::vector<std::pair<std::uint64_t, std::string>> out;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.rfind("seed-", 0) != 0 || name.size() == 5) continue;
    if (!std::all_of(name.begin() + 5, name.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    if (!isDir(dir + "/" + name)) continue;
    out.emplace_back(std::stoull(name.substr(5)), name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

// Subfolders, by name.
std::vector<std::string> subDirs(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name != "." && name != ".." && isDir(dir + "/" + name)) out.push_back(name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

// ---------------------------------------------------------------------------------------------
// Text: HTML and JSON

std::string html(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// Shortest text that reads back as the same double: the page sees the recorded values exactly.
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "—";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// JSON string; '<' is escaped so the text can never close the <script> element it sits in.
std::string jstr(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        o += "\\\"";
        break;
      case '\\':
        o += "\\\\";
        break;
      case '\n':
        o += "\\n";
        break;
      case '\r':
        o += "\\r";
        break;
      case '\t':
        o += "\\t";
        break;
      case '<':
        o += "\\u003c";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

std::string pbJson(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  std::string s;
  (void)google::protobuf::util::MessageToJsonString(m, &s, o);
  std::string safe;
  for (char c : s) {
    if (c == '<')
      safe += "\\u003c";
    else
      safe += c;
  }
  return safe;
}

// ---------------------------------------------------------------------------------------------
// What a run folder holds

struct RunData {
  std::string dir;
  std::uint64_t seed = 0;
  proto::Summary summary;
  proto::Manifest manifest;
  std::vector<proto::TrialRecord> trials;
  std::string log_note;  // damage the log reader recovered from, if any
};

RunData readRun(const std::string& dir, bool need_log) {
  RunData r;
  r.dir = dir;
  r.summary = readJson<proto::Summary>(dir + "/summary.json");
  r.manifest = readJson<proto::Manifest>(dir + "/manifest.json");
  r.seed = r.summary.seed();
  if (r.manifest.scenario_text().empty()) {
    throw ReportInputError(dir +
                           "/manifest.json: has no scenario_text (the run's canonical scenario)");
  }
  if (!need_log) return r;
  const std::string log = dir + "/log.ttlog";
  if (!isFile(log)) throw ReportInputError(log + ": cannot read (missing)");
  LogReadResult lr;
  try {
    lr = readLog(log);
  } catch (const std::exception& e) {
    throw ReportInputError(log + ": " + e.what());
  }
  if (lr.bad_magic) throw ReportInputError(log + ": not a ttsim log (bad magic)");
  for (const auto& rec : lr.records) {
    if (rec.has_trial()) r.trials.push_back(rec.trial());
  }
  if (lr.corrupt_records || lr.truncated_tail || lr.bytes_lost) r.log_note = lr.report();
  return r;
}

LoadedScenario scenarioOf(const RunData& r) {
  try {
    return loadScenarioText(r.manifest.scenario_text(), r.dir + "/manifest.json (scenario_text)",
                            validationEnv());
  } catch (const ScenarioError& e) {
    throw ReportInputError(std::string(e.what()));
  }
}

// ---------------------------------------------------------------------------------------------
// The paper's numbers (../shared/reference/paper_results.md), keyed by scenario name. A
// scenario without an entry shows "—".

struct PaperRow {
  std::string quantity;
  std::string paper;
};
struct PaperEntry {
  std::string id;
  std::string setting;
  std::vector<PaperRow> rows;
};

const std::map<std::string, PaperEntry>& paperTable() {
  static const std::map<std::string, PaperEntry> t = {
      {"primitives_fig4",
       {"P1",
        "DMP formulations, goal changed by 0.15 m and 0.4 m/s (Fig. 4)",
        {{"final velocity",
          "Ijspeert cannot reach the final velocity (ends at 0); Kober reaches it inaccurately; "
          "the modified hitting DMP reduces the inaccuracy \"drastically\" and stays closer to the "
          "shape"}}}},
      {"primitives_fig4_online",
       {"P1",
        "DMP formulations, goal changed during the movement (Fig. 4, online variant)",
        {{"final velocity",
          "Ijspeert cannot reach the final velocity (ends at 0); Kober reaches it inaccurately; "
          "the modified hitting DMP reduces the inaccuracy \"drastically\""}}}},
      {"primitives_fig5",
       {"P2",
        "Acceleration profile after a goal change (Fig. 5)",
        {{"acceleration",
          "Ijspeert/Kober: acceleration peak at the start; modified DMP: acceleration so small "
          "it looks like zero beside them"}}}},
      {"primitives_table2",
       {"P3",
        "Goal-perturbation accuracy (Table 2)",
        {{"mean position error at T_f", "0.0028–0.0054 rad (real robot 0.0017 rad)"},
         {"mean velocity error at T_f", "0.057–0.17 rad/s (real robot 0.0431 rad/s)"}}}},
  };
  return t;
}

// ---------------------------------------------------------------------------------------------
// Static sections

std::string summaryTable(const proto::Summary& s) {
  std::ostringstream o;
  o << "<table id=\"summary-table\"><tr><th>scenario</th><td>" << html(s.scenario()) << "</td></tr>"
    << "<tr><th>seed</th><td>" << s.seed() << "</td></tr>"
    << "<tr><th>trials</th><td class=\"num\">" << s.trials() << "</td></tr>"
    << "<tr><th>success rate</th><td class=\"num\">" << fixed(s.success_rate(), 3) << "</td></tr>"
    << "<tr><th>mean landing error</th><td class=\"num\">" << fixed(s.mean_landing_error_m(), 3)
    << " m</td></tr>"
    << "<tr><th>simulated time</th><td class=\"num\">" << fixed(s.sim_time_s(), 2) << " s</td></tr>"
    << "<tr><th>wall time</th><td class=\"num\">" << fixed(s.wall_time_s(), 2) << " s</td></tr>"
    << "<tr><th>events</th><td class=\"num\">" << s.events() << "</td></tr>"
    << "<tr><th>digest</th><td><code>" << html(s.digest()) << "</code></td></tr>"
    << "<tr><th>scenario sha256</th><td><code>" << html(s.scenario_sha256()) << "</code></td></tr>"
    << "</table>";
  if (s.phase_size()) {
    o << "<h3>Per study phase</h3><table id=\"phase-table\"><tr><th>phase</th><th>trials</th>"
         "<th>success rate</th><th>mean landing error [m]</th><th>mean reward</th></tr>";
    for (const auto& p : s.phase()) {
      o << "<tr><td>" << html(p.name()) << "</td><td class=\"num\">" << p.trials()
        << "</td><td class=\"num\">" << fixed(p.success_rate(), 3) << "</td><td class=\"num\">"
        << fixed(p.mean_landing_error_m(), 3) << "</td><td class=\"num\">"
        << fixed(p.mean_reward(), 3) << "</td></tr>";
    }
    o << "</table>";
  }
  return o.str();
}

// 95 % Student-t half-width of a mean over n values (n >= 2).
double halfWidth95(const std::vector<double>& v) {
  static const double kT[] = {12.706, 4.303, 3.182, 2.776, 2.571,
                              2.447,  2.365, 2.306, 2.262, 2.228};
  const std::size_t n = v.size();
  if (n < 2) return 0.0;
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(n);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  const double sd = std::sqrt(ss / static_cast<double>(n - 1));
  const double t = n - 1 <= 10 ? kT[n - 2] : 1.96;
  return t * sd / std::sqrt(static_cast<double>(n));
}

double mean(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x;
  return v.empty() ? 0.0 : m / static_cast<double>(v.size());
}

std::string seedsSummary(const std::vector<RunData>& runs) {
  std::ostringstream o;
  o << "<table id=\"seeds-table\"><tr><th>seed</th><th>trials</th><th>success rate</th>"
       "<th>mean landing error [m]</th><th>digest</th></tr>";
  for (const auto& r : runs) {
    o << "<tr><td>" << r.seed << "</td><td class=\"num\">" << r.summary.trials()
      << "</td><td class=\"num\">" << fixed(r.summary.success_rate(), 3)
      << "</td><td class=\"num\">" << fixed(r.summary.mean_landing_error_m(), 3)
      << "</td><td><code>" << html(r.summary.digest()) << "</code></td></tr>";
  }
  o << "</table><h3>Over seeds (mean and 95 % Student-t interval)</h3>"
       "<table id=\"seeds-phase-table\"><tr><th>phase</th><th>seeds</th><th>success rate</th>"
       "<th>mean landing error [m]</th></tr>";
  std::vector<std::string> names;
  for (const auto& r : runs) {
    for (const auto& p : r.summary.phase()) {
      if (std::find(names.begin(), names.end(), p.name()) == names.end()) names.push_back(p.name());
    }
  }
  names.push_back("(all)");
  for (const auto& name : names) {
    std::vector<double> sr, err;
    for (const auto& r : runs) {
      if (name == "(all)") {
        sr.push_back(r.summary.success_rate());
        err.push_back(r.summary.mean_landing_error_m());
      }
      for (const auto& p : r.summary.phase()) {
        if (p.name() == name) {
          sr.push_back(p.success_rate());
          err.push_back(p.mean_landing_error_m());
        }
      }
    }
    o << "<tr><td>" << html(name) << "</td><td class=\"num\">" << sr.size()
      << "</td><td class=\"num\">" << fixed(mean(sr), 3) << " ± " << fixed(halfWidth95(sr), 3)
      << "</td><td class=\"num\">" << fixed(mean(err), 3) << " ± " << fixed(halfWidth95(err), 3)
      << "</td></tr>";
  }
  o << "</table>";
  return o.str();
}

std::string paperSection(const std::string& scenario, const std::vector<RunData>& runs,
                         const proto::PrimitiveStudyResult* study) {
  std::ostringstream o;
  o << "<section id=\"paper\"><h2>Beside the paper</h2>";
  const auto it = paperTable().find(scenario);
  if (it == paperTable().end()) {
    // Trial studies: success and landing error of this run, the paper's column empty.
    o << "<p class=\"note\">The paper reports no numbers for a scenario named \"" << html(scenario)
      << "\" (numbers are keyed by scenario name; see paper_results.md).</p>"
         "<table id=\"paper-table\"><tr><th>phase</th><th>quantity</th><th>this "
         "run</th><th>paper</th></tr>";
    std::vector<std::string> names;
    for (const auto& r : runs) {
      for (const auto& p : r.summary.phase()) {
        if (std::find(names.begin(), names.end(), p.name()) == names.end())
          names.push_back(p.name());
      }
    }
    for (const auto& name : names) {
      std::vector<double> sr, err;
      for (const auto& r : runs) {
        for (const auto& p : r.summary.phase()) {
          if (p.name() == name) {
            sr.push_back(p.success_rate());
            err.push_back(p.mean_landing_error_m());
          }
        }
      }
      o << "<tr><td>" << html(name) << "</td><td>success rate</td><td class=\"num\">"
        << fixed(mean(sr), 3) << "</td><td class=\"num\">—</td></tr><tr><td>" << html(name)
        << "</td><td>mean landing error [m]</td><td class=\"num\">" << fixed(mean(err), 3)
        << "</td><td class=\"num\">—</td></tr>";
    }
    o << "</table></section>";
    return o.str();
  }
  const PaperEntry& e = it->second;
  o << "<p>" << html(e.id) << ": " << html(e.setting)
    << "</p><table id=\"paper-table\"><tr>"
       "<th>quantity</th><th>paper</th></tr>";
  for (const auto& r : e.rows) {
    o << "<tr><td>" << html(r.quantity) << "</td><td>" << html(r.paper) << "</td></tr>";
  }
  o << "</table>";
  if (study && study->perturbation_size()) {
    o << "<h3>Table 2: this study beside the paper</h3><table id=\"paper-table2\"><tr>"
         "<th>configuration</th><th>formulation</th><th>samples</th>"
         "<th>position error [rad] (this study)</th><th>position error [rad] (paper)</th>"
         "<th>velocity error [rad/s] (this study)</th><th>velocity error [rad/s] (paper)</th></tr>";
    for (const auto& p : study->perturbation()) {
      const auto& c = p.configuration();
      auto paper = [](bool has, double m, double s, int d) {
        return has ? fixed(m, d) + " ± " + fixed(s, d) : std::string("—");
      };
      o << "<tr><td>" << html(c.name()) << "</td><td>"
        << html(proto::PrimitiveFormulation_Name(p.formulation())) << "</td><td class=\"num\">"
        << p.samples() << "</td><td class=\"num\">" << fixed(p.position_error_mean_rad(), 5)
        << " ± " << fixed(p.position_error_std_rad(), 5) << "</td><td class=\"num\">"
        << paper(c.has_paper_position_error_mean_rad(), c.paper_position_error_mean_rad(),
                 c.paper_position_error_std_rad(), 4)
        << "</td><td class=\"num\">" << fixed(p.velocity_error_mean_rad_s(), 3) << " ± "
        << fixed(p.velocity_error_std_rad_s(), 3) << "</td><td class=\"num\">"
        << paper(c.has_paper_velocity_error_mean_rad_s(), c.paper_velocity_error_mean_rad_s(),
                 c.paper_velocity_error_std_rad_s(), 3)
        << "</td></tr>";
    }
    o << "</table>";
  }
  if (study && study->goal_change_size()) {
    o << "<h3>Goal change: this study</h3><table id=\"paper-goal-change\"><tr><th>formulation</th>"
         "<th>mean position error at T_f [rad]</th><th>mean velocity error at T_f [rad/s]</th>"
         "<th>max peak acceleration after the change [rad/s²]</th></tr>";
    for (const auto& g : study->goal_change()) {
      o << "<tr><td>" << html(proto::PrimitiveFormulation_Name(g.formulation()))
        << "</td><td class=\"num\">" << fixed(g.mean_position_error_rad(), 5)
        << "</td><td class=\"num\">" << fixed(g.mean_velocity_error_rad_s(), 4)
        << "</td><td class=\"num\">" << fixed(g.max_peak_acceleration_rad_s2(), 2) << "</td></tr>";
    }
    o << "</table>";
  }
  o << "</section>";
  return o.str();
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string csvTable(const std::string& name, const std::string& text,
                     std::size_t max_rows = kMaxCsvRows) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty()) lines.push_back(l);
  }
  std::ostringstream o;
  o << "<h3>" << html(name) << "</h3>";
  if (lines.empty()) return o.str() + "<p class=\"absent\">empty file</p>";
  const std::size_t rows = lines.size() - 1;
  if (rows > max_rows) {
    o << "<p class=\"note\">First " << max_rows << " of " << rows << " rows; the whole table is "
      << html(name) << " in the run folder.</p>";
  }
  o << "<div class=\"csv-wrap\"><table class=\"csv\" data-file=\"" << html(name)
    << "\" data-rows=\"" << rows << "\"><tr>";
  for (const auto& h : splitCsvLine(lines[0])) o << "<th>" << html(h) << "</th>";
  o << "</tr>";
  for (std::size_t i = 1; i < lines.size() && i <= max_rows; ++i) {
    o << "<tr>";
    for (const auto& c : splitCsvLine(lines[i])) o << "<td>" << html(c) << "</td>";
    o << "</tr>";
  }
  o << "</table></div>";
  return o.str();
}

// An SVG file, inline: without its XML prolog and doctype, which are not allowed inside HTML.
std::string inlineSvg(const std::string& text) {
  const auto start = text.find("<svg");
  if (start == std::string::npos) return "<p class=\"absent\">not an SVG file</p>";
  return text.substr(start);
}

std::string studySection(const std::string& dir, const proto::PrimitiveStudyResult* study) {
  std::ostringstream o;
  o << "<section id=\"studies\"><h2>Primitive studies</h2>";
  if (!study) {
    o << "<p class=\"absent\">This folder holds no primitive study (no result.json): "
         "no movement-primitive plots to show.</p></section>";
    return o.str();
  }
  o << "<p>Study <b>" << html(study->name()) << "</b> ("
    << html(proto::PrimitiveStudyKind_Name(study->kind())) << "), seed " << study->seed() << ", "
    << study->dofs() << " DoFs, demonstration " << fixed(study->demonstration_duration_s(), 3)
    << " s.</p>";
  std::vector<std::string> svgs, csvs;
  for (const auto& f : study->file()) {
    const auto dot = f.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : f.substr(dot + 1);
    if (ext == "svg") svgs.push_back(f);
    if (ext == "csv") csvs.push_back(f);
  }
  for (const auto& f : svgs) {
    o << "<div class=\"study-plot\" data-file=\"" << html(f) << "\"><div class=\"title\">"
      << html(f) << "</div>" << inlineSvg(readFile(dir + "/" + f)) << "</div>";
  }
  if (svgs.empty()) o << "<p class=\"absent\">The study wrote no SVG plots.</p>";
  for (const auto& f : csvs) o << csvTable(f, readFile(dir + "/" + f));
  o << "</section>";
  return o.str();
}

std::string manifestSection(const proto::Manifest& m) {
  std::ostringstream o;
  o << "<section id=\"manifest\"><h2>Manifest</h2><table id=\"manifest-table\">"
    << "<tr><th>ttsim</th><td>" << html(m.ttsim_version()) << "</td></tr>"
    << "<tr><th>scenario path</th><td>" << html(m.scenario_path()) << "</td></tr>"
    << "<tr><th>scenario sha256</th><td><code>" << html(m.scenario_sha256()) << "</code></td></tr>"
    << "<tr><th>seed</th><td>" << m.seed() << "</td></tr>"
    << "<tr><th>trials planned</th><td>" << m.trials() << "</td></tr>"
    << "<tr><th>build flags</th><td><code>" << html(m.build_flags()) << "</code></td></tr>";
  for (const auto& l : m.library()) {
    o << "<tr><th>" << html(l.name()) << "</th><td>" << html(l.version()) << "</td></tr>";
  }
  for (const auto& p : m.plugin_library_sha256()) {
    o << "<tr><th>plugin library</th><td><code>" << html(p) << "</code></td></tr>";
  }
  o << "</table><details><summary>canonical scenario text</summary><pre class=\"scenario\">"
    << html(m.scenario_text()) << "</pre></details></section>";
  return o.str();
}

// ---------------------------------------------------------------------------------------------
// The data the page script draws from

// The arm's kinematics as the simulator uses them (models/arm/wam7w.pbtxt, the table
// arm::DhChain reads): mounting base, the standard-DH table and the racket in the flange
// frame. The page draws the link chain from these and the traced joint angles; it keeps no
// copy of its own.
std::string armJson(const proto::ArmParams& p) {
  std::ostringstream o;
  o << "{\"name\":" << jstr(p.name()) << ",\"control_rate_hz\":" << num(p.control_rate_hz())
    << ",\"base_to_shoulder_m\":" << num(p.base_to_shoulder_m())
    << ",\"base_q_wxyz\":[" << num(p.base_qw()) << "," << num(p.base_qx()) << ","
    << num(p.base_qy()) << "," << num(p.base_qz()) << "],\"dh\":[";
  for (int i = 0; i < p.joint_size(); ++i) {
    const auto& j = p.joint(i);
    o << (i ? "," : "") << "{\"name\":" << jstr(j.name()) << ",\"a_m\":" << num(j.dh_a_m())
      << ",\"alpha_rad\":" << num(j.dh_alpha_rad()) << ",\"d_m\":" << num(j.dh_d_m())
      << ",\"theta_offset_rad\":" << num(j.dh_theta_offset_rad()) << "}";
  }
  const auto& r = p.racket();
  o << "],\"racket\":{\"radius_m\":" << num(r.radius_m())
    << ",\"thickness_m\":" << num(r.thickness_m()) << ",\"center_in_flange_m\":["
    << num(r.center_in_flange_m().x()) << "," << num(r.center_in_flange_m().y()) << ","
    << num(r.center_in_flange_m().z()) << "],\"normal_in_flange\":["
    << num(r.normal_in_flange().x()) << "," << num(r.normal_in_flange().y()) << ","
    << num(r.normal_in_flange().z()) << "]}}";
  return o.str();
}

std::string numArray(const google::protobuf::RepeatedField<double>& v) {
  std::string o = "[";
  for (int i = 0; i < v.size(); ++i) o += (i ? "," : "") + num(v.Get(i));
  return o + "]";
}

std::string uintArray(const google::protobuf::RepeatedField<std::uint32_t>& v) {
  std::string o = "[";
  for (int i = 0; i < v.size(); ++i) o += (i ? "," : "") + std::to_string(v.Get(i));
  return o + "]";
}

// A learning agent's view of one trial (log.proto AgentTrialRecord); absent fields are null.
std::string agentJson(const proto::AgentTrialRecord& a) {
  auto optNum = [](bool has, double v) { return has ? num(v) : std::string("null"); };
  auto optUint = [](bool has, std::uint32_t v) {
    return has ? std::to_string(v) : std::string("null");
  };
  std::ostringstream o;
  o << "{\"mode\":" << (a.has_mode() ? jstr(a.mode()) : "null")
    << ",\"executed\":" << (a.executed() ? "true" : "false")
    << ",\"refused\":" << (a.has_refused() ? jstr(a.refused()) : "null") << ",\"hit\":"
    << (a.hit_position_m_size() == 3 ? numArray(a.hit_position_m()) : std::string("null"))
    << ",\"hit_t_s\":" << optNum(a.has_hit_t_s(), a.hit_t_s())
    << ",\"primitive\":" << uintArray(a.primitive())
    << ",\"coefficient\":" << numArray(a.coefficient())
    << ",\"mixed\":" << optUint(a.has_mixed(), a.mixed())
    << ",\"dominant\":" << optUint(a.has_dominant(), a.dominant())
    << ",\"reward\":" << optNum(a.has_reward(), a.reward())
    << ",\"learned\":" << (a.learned() ? "true" : "false")
    << ",\"active\":" << optUint(a.has_active_primitives(), a.active_primitives())
    << ",\"pruned_now\":" << uintArray(a.pruned_now())
    << ",\"library_size\":" << optUint(a.has_library_size(), a.library_size())
    << ",\"crkr_cost\":" << optNum(a.has_crkr_cost(), a.crkr_cost())
    << ",\"crkr_variance\":" << optNum(a.has_crkr_variance(), a.crkr_variance())
    << ",\"distance_m\":"
    << optNum(a.has_ball_racket_distance_m(), a.ball_racket_distance_m()) << "}";
  return o.str();
}


std::string trialJson(const proto::TrialRecord& t) {
  std::ostringstream o;
  o << "{\"i\":" << t.index() << ",\"phase\":" << jstr(t.phase())
    << ",\"outcome\":" << jstr(proto::Outcome_Name(t.outcome()))
    << ",\"success\":" << (t.success() ? "true" : "false")
    << ",\"err\":" << num(t.landing_error_m()) << ",\"reward\":" << num(t.reward())
    << ",\"serve\":";
  if (t.has_serve_landing_m()) {
    o << "[" << num(t.serve_landing_m().x()) << "," << num(t.serve_landing_m().y()) << "]";
  } else {
    o << "null";
  }
  o << ",\"ret\":";
  if (t.has_return_landing_m()) {
    o << "[" << num(t.return_landing_m().x()) << "," << num(t.return_landing_m().y()) << "]";
  } else {
    o << "null";
  }
  o << ",\"metrics\":{";
  // A metric that repeats keeps its last value, as a map would.
  std::map<std::string, double> metrics;
  for (const auto& m : t.metric()) metrics[m.name()] = m.value();
  bool first = true;
  for (const auto& [k, v] : metrics) {
    o << (first ? "" : ",") << jstr(k) << ":" << num(v);
    first = false;
  }
  o << "}";
  if (t.has_agent()) o << ",\"agent\":" << agentJson(t.agent());
  o << "}";
  return o.str();
}

std::string traceJson(const proto::TrialRecord& t) {
  const auto& tr = t.trace();
  std::ostringstream o;
  o << "{\"trial\":" << t.index() << ",\"rate_hz\":" << num(tr.rate_hz()) << ",\"ball\":[";
  for (int i = 0; i < tr.ball_size(); ++i) {
    const auto& b = tr.ball(i);
    o << (i ? "," : "") << "[" << num(b.t_s()) << "," << num(b.x()) << "," << num(b.y()) << ","
      << num(b.z()) << "," << num(b.vx()) << "," << num(b.vy()) << "," << num(b.vz()) << ","
      << (b.in_flight() ? 1 : 0) << "]";
  }
  o << "],\"contact\":[";
  for (int i = 0; i < tr.contact_size(); ++i) {
    const auto& c = tr.contact(i);
    o << (i ? "," : "") << "{\"t\":" << num(c.t_s())
      << ",\"surface\":" << jstr(proto::Surface_Name(c.surface())) << ",\"p\":[" << num(c.px())
      << "," << num(c.py()) << "," << num(c.pz()) << "],\"v_in\":[" << num(c.vx_in()) << ","
      << num(c.vy_in()) << "," << num(c.vz_in()) << "],\"v_out\":[" << num(c.vx_out()) << ","
      << num(c.vy_out()) << "," << num(c.vz_out())
      << "],\"at_rest\":" << (c.at_rest() ? "true" : "false") << "}";
  }
  o << "],\"racket\":[";
  for (int i = 0; i < tr.racket_size(); ++i) {
    const auto& r = tr.racket(i);
    o << (i ? "," : "") << "[" << num(r.t_s()) << "," << num(r.x()) << "," << num(r.y()) << ","
      << num(r.z()) << "," << num(r.nx()) << "," << num(r.ny()) << "," << num(r.nz());
    // The arm's joint angles when the trace has them: the page draws the link chain from them.
    if (r.q_size() == 7) {
      for (int j = 0; j < 7; ++j) o << "," << num(r.q(j));
    }
    o << "]";
  }
  o << "]}";
  return o.str();
}

std::string geometryJson(const proto::Scenario& sc) {
  const auto& w = sc.world();
  const auto& t = w.table();
  std::ostringstream o;
  o << "{\"base_height_m\":" << num(w.base_height_m())
    << ",\"table_length_m\":" << num(t.length_m()) << ",\"table_width_m\":" << num(t.width_m())
    << ",\"table_height_m\":" << num(t.height_m())
    << ",\"table_distance_m\":" << num(t.distance_m())
    << ",\"net_height_m\":" << num(t.net_height_m())
    << ",\"net_overhang_m\":" << num(t.net_overhang_m())
    << ",\"ball_radius_m\":" << num(w.ball().radius_m()) << ",\"bounce_area\":";
  // The area the launcher really served over, whatever its mode.
  bool have_area = true;
  proto::Area a;
  try {
    a = models::launcherBounceArea(sc);
  } catch (const std::exception&) {
    have_area = false;
  }
  if (have_area) {
    o << "{\"center_x_m\":" << num(a.center_x_m()) << ",\"center_y_m\":" << num(a.center_y_m())
      << ",\"width_x_m\":" << num(a.width_x_m()) << ",\"depth_y_m\":" << num(a.depth_y_m()) << "}";
  } else {
    o << "null";
  }
  o << "}";
  return o.str();
}

// Fills {{KEY}} placeholders in one pass, so a value can never be mistaken for a placeholder.
std::string fillTemplate(const std::string& tpl, const std::map<std::string, std::string>& values) {
  std::string out;
  std::size_t pos = 0;
  for (;;) {
    const auto open = tpl.find("{{", pos);
    if (open == std::string::npos) break;
    const auto close = tpl.find("}}", open);
    if (close == std::string::npos) break;
    const auto it = values.find(tpl.substr(open + 2, close - open - 2));
    if (it == values.end()) {
      out.append(tpl, pos, close + 2 - pos);
    } else {
      out.append(tpl, pos, open - pos);
      out += it->second;
    }
    pos = close + 2;
  }
  out.append(tpl, pos, std::string::npos);
  return out;
}

}  // namespace

std::string buildReportHtml(const std::string& run_dir_in) {
  std::string run_dir = run_dir_in;
  while (run_dir.size() > 1 && run_dir.back() == '/') run_dir.pop_back();
  if (!isDir(run_dir)) throw ReportInputError(run_dir + ": not a folder");

  // What kind of folder: one run, a primitive study, or several seeds.
  std::vector<RunData> runs;
  std::string kind;
  proto::PrimitiveStudyResult study;
  bool has_study = false;
  if (isFile(run_dir + "/result.json")) {
    kind = "primitive";
    study = readJson<proto::PrimitiveStudyResult>(run_dir + "/result.json");
    has_study = true;
    runs.push_back(readRun(run_dir, /*need_log=*/false));
  } else if (isFile(run_dir + "/summary.json")) {
    kind = "run";
    runs.push_back(readRun(run_dir, /*need_log=*/true));
  } else if (isFile(run_dir + "/merged.csv")) {
    // A merged sweep: its runs differ in their settings, so they are not pooled into curves;
    // the page shows the merged table, and each run has its own report.
    kind = "sweep";
    const auto ids = subDirs(run_dir + "/runs");
    if (ids.empty()) throw ReportInputError(run_dir + "/runs: no run folders in this sweep");
    runs.push_back(readRun(run_dir + "/runs/" + ids.front(), /*need_log=*/false));
  } else {
    const auto seeds = seedDirs(run_dir);
    if (seeds.empty()) {
      throw ReportInputError(run_dir + "/summary.json: cannot read (missing); " + run_dir +
                             " is not a run folder (expected summary.json, result.json, merged.csv "
                             "or seed-N/ subfolders)");
    }
    kind = "seeds";
    for (const auto& [seed, name] : seeds) runs.push_back(readRun(run_dir + "/" + name, true));
  }
  const LoadedScenario sc = scenarioOf(runs.front());
  const std::string scenario_name = kind == "sweep"              ? "sweep of " + sc.scenario.name()
                                    : sc.scenario.name().empty() ? runs.front().summary.scenario()
                                                                 : sc.scenario.name();

  // Static sections, rendered here; charts, maps and the replay are drawn by the page script.
  std::ostringstream body;
  body << "<section id=\"summary\"><h2>Summary</h2>";
  if (kind == "sweep") {
    body << "<p>A sweep over scenario <b>" << html(sc.scenario.name())
         << "</b>: its runs differ in their "
         << "settings, so they are not pooled here. Each run is a folder under runs/ with its own "
            "report "
         << "(<code>ttsim report DIR/runs/&lt;id&gt;</code>). The manifest below is that of the "
            "first run, "
         << html(runs.front().dir.substr(run_dir.size() + 1)) << ".</p>"
         << csvTable("merged.csv", readFile(run_dir + "/merged.csv"), 1000);
    runs.front().trials.clear();
  } else if (kind == "seeds") {
    body << "<p>" << runs.size() << " seeds of scenario <b>" << html(scenario_name) << "</b>.</p>"
         << seedsSummary(runs);
  } else {
    body << summaryTable(runs.front().summary);
  }
  for (const auto& r : runs) {
    if (!r.log_note.empty()) {
      body << "<p class=\"absent\">" << html(r.dir)
           << "/log.ttlog was damaged: " << html(r.log_note) << "</p>";
    }
  }
  body << "</section>";
  body << paperSection(scenario_name, kind == "sweep" ? std::vector<RunData>{} : runs,
                       has_study ? &study : nullptr);
  body << "<section id=\"curves\"><h2>Learning curves</h2><div id=\"curves-body\"></div></section>"
       << "<section id=\"maps\"><h2>Hitting manifold (the paper's Fig. 10)</h2><div "
          "id=\"maps-body\"></div></section>"
       << "<section id=\"usage\"><h2>Primitive usage and pruning</h2><div "
          "id=\"usage-body\"></div></section>"
       << "<section id=\"crkr\"><h2>CrKR: cost and hit rate</h2><div id=\"crkr-body\"></div></section>";
  body << studySection(run_dir, has_study ? &study : nullptr);
  body << "<section id=\"replay\"><h2>3-D replay</h2><div id=\"replay-body\"></div></section>";
  body << manifestSection(runs.front().manifest);
  body << "<noscript><p class=\"absent\">Charts, maps and the replay need "
          "JavaScript.</p></noscript>";

  // The data. Phases come from the scenario's study (a primitive study has none).
  std::ostringstream data;
  data << "{\"kind\":" << jstr(kind) << ",\"scenario\":" << jstr(scenario_name)
       << ",\"curve_window\":" << kCurveWindow << ",\"geometry\":" << geometryJson(sc.scenario)
       << ",\"arm\":" << armJson(arm::wam7wParams())
       << ",\"phases\":[";
  for (int i = 0; i < sc.scenario.study().phase_size(); ++i) {
    const auto& p = sc.scenario.study().phase(i);
    data << (i ? "," : "") << "{\"name\":" << jstr(p.name()) << ",\"trials\":" << p.trials()
         << ",\"learning\":" << (p.learning() ? "true" : "false") << "}";
  }
  data << "],\"runs\":[";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const auto& r = runs[k];
    data << (k ? "," : "") << "{\"seed\":" << r.seed << ",\"summary\":" << pbJson(r.summary)
         << ",\"trials\":[";
    for (std::size_t i = 0; i < r.trials.size(); ++i)
      data << (i ? "," : "") << trialJson(r.trials[i]);
    data << "],\"traces\":[";
    bool first = true;
    for (const auto& t : r.trials) {
      if (!t.has_trace()) continue;
      data << (first ? "" : ",") << traceJson(t);
      first = false;
    }
    data << "]}";
  }
  data << "]}";

  const std::string title = "ttsim report: " + scenario_name;
  return fillTemplate(std::string(assets::kReportTemplate, assets::kReportTemplateSize),
                      {{"TITLE", html(title)},
                       {"STYLE", std::string(assets::kReportStyle, assets::kReportStyleSize)},
                       {"STATIC", body.str()},
                       {"DATA", data.str()},
                       {"SCRIPT", std::string(assets::kReportScript, assets::kReportScriptSize)}});
}

std::string writeReport(const std::string& run_dir) {
  const std::string page = buildReportHtml(run_dir);
  std::string dir = run_dir;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  const std::string path = dir + "/report.html";
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << page;
  if (!out.flush()) throw std::runtime_error(path + ": write failed");
  return path;
}

}  // namespace ttsim::app
