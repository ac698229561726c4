#include "engine/scenario.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/files.h"
#include "engine/sha256.h"
#include "engine/time.h"

extern const char kTtsimDefaultScenario[];
extern const char kTtsimDefaultsLayer[];

namespace ttsim {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::TextFormat;

std::string Diagnostic::str() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line << ":" << column;
  os << ": " << message;
  return os.str();
}

namespace {

std::string joinDiagnostics(const std::vector<Diagnostic>& d) {
  std::string s;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (i) s += "\n";
    s += d[i].str();
  }
  return s;
}

}  // namespace

ScenarioError::ScenarioError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(joinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

const char* defaultScenarioText() { return kTtsimDefaultScenario; }
const char* defaultsLayerText() { return kTtsimDefaultsLayer; }

std::string canonicalText(const proto::Scenario& s) {
  std::string out;
  TextFormat::Printer printer;
  printer.SetUseShortRepeatedPrimitives(true);
  printer.PrintToString(s, &out);
  return out;
}

namespace {

// ---------------------------------------------------------------------------------------
// Semantic validation with source locations.
//
// A Checker stands at one message of the scenario. It knows the message's path
// ("world.table") and the ParseInfoTree of the user's file at that message (null if the
// user did not write that message: its values came from the defaults layer), and reports
// "file:line:col: path.field = value: expected ..." diagnostics.
class Checker {
 public:
  Checker(const std::string& file, const Message& msg, const TextFormat::ParseInfoTree* tree,
          std::string path, int line, int col, std::vector<Diagnostic>* out)
      : file_(file), msg_(msg), tree_(tree), path_(std::move(path)), line_(line), col_(col),
        out_(out) {}

  const Message& msg() const { return msg_; }

  Checker child(const char* field, int index = -1) const {
    const FieldDescriptor* fd = descriptorOf(field);
    const Reflection* r = msg_.GetReflection();
    const Message& sub = index >= 0 ? r->GetRepeatedMessage(msg_, fd, index)
                                    : r->GetMessage(msg_, fd);
    const TextFormat::ParseInfoTree* sub_tree =
        tree_ ? tree_->GetTreeForNested(fd, index) : nullptr;
    int line = line_, col = col_;
    locate(fd, index, &line, &col);
    std::string p = path_.empty() ? field : path_ + "." + field;
    if (index >= 0) p += "[" + std::to_string(index) + "]";
    return Checker(file_, sub, sub_tree, p, line, col, out_);
  }

  double num(const char* field) const {
    const FieldDescriptor* fd = descriptorOf(field);
    const Reflection* r = msg_.GetReflection();
    switch (fd->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE: return r->GetDouble(msg_, fd);
      case FieldDescriptor::CPPTYPE_FLOAT: return r->GetFloat(msg_, fd);
      case FieldDescriptor::CPPTYPE_UINT32: return r->GetUInt32(msg_, fd);
      case FieldDescriptor::CPPTYPE_UINT64: return static_cast<double>(r->GetUInt64(msg_, fd));
      case FieldDescriptor::CPPTYPE_INT32: return r->GetInt32(msg_, fd);
      case FieldDescriptor::CPPTYPE_INT64: return static_cast<double>(r->GetInt64(msg_, fd));
      case FieldDescriptor::CPPTYPE_ENUM: return r->GetEnumValue(msg_, fd);
      case FieldDescriptor::CPPTYPE_BOOL: return r->GetBool(msg_, fd) ? 1 : 0;
      default: return 0;
    }
  }
  bool has(const char* field) const {
    return msg_.GetReflection()->HasField(msg_, descriptorOf(field));
  }

  /// Report a problem with `field` (or the message itself when field is null).
  void fail(const char* field, const std::string& value, const std::string& expected,
            int index = -1) const {
    int line = line_, col = col_;
    std::string p = path_;
    if (field) {
      locate(descriptorOf(field), index, &line, &col);
      p = path_.empty() ? field : path_ + "." + field;
      if (index >= 0) p += "[" + std::to_string(index) + "]";
    }
    std::string m = p;
    if (!value.empty()) m += " = " + value;
    m += ": expected " + expected;
    out_->push_back({file_, line, col, m});
  }

  /// Numeric range check; `what` describes the quantity with its unit.
  void range(const char* field, double lo, double hi, bool lo_open, bool hi_open,
             const std::string& what) const {
    const double v = num(field);
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      std::ostringstream e;
      e << what << " in " << (lo_open ? "(" : "[") << fmt(lo) << ", " << fmt(hi)
        << (hi_open ? ")" : "]");
      fail(field, fmt(v), e.str());
    }
  }
  void positive(const char* field, double hi, const std::string& what) const {
    range(field, 0, hi, true, false, what);
  }
  void required(const char* field, const std::string& what) const {
    if (!has(field)) fail(field, "", what + " (field is required)");
  }

  static std::string fmt(double v) {
    std::ostringstream os;
    os.precision(10);
    os << v;
    return os.str();
  }

 private:
  const FieldDescriptor* descriptorOf(const char* field) const {
    const FieldDescriptor* fd = msg_.GetDescriptor()->FindFieldByName(field);
    if (!fd) throw std::logic_error(std::string("validator: no field ") + field);
    return fd;
  }
  void locate(const FieldDescriptor* fd, int index, int* line, int* col) const {
    if (!tree_) return;
    const auto loc = tree_->GetLocation(fd, index);
    if (loc.line >= 0) {
      *line = loc.line + 1;
      *col = loc.column + 1;
    }
  }

  const std::string& file_;
  const Message& msg_;
  const TextFormat::ParseInfoTree* tree_;
  std::string path_;
  int line_, col_;
  std::vector<Diagnostic>* out_;
};

// Seconds that must sit on the nanosecond timeline (within rounding of the decimal input).
void checkNs(const Checker& c, const char* field) {
  const double v = c.num(field);
  const double ns = v * 1e9;
  if (std::isfinite(ns) && std::fabs(ns - std::nearbyint(ns)) > 1e-3) {
    c.fail(field, Checker::fmt(v), "a time that is a whole number of nanoseconds");
  }
}

// Schema version first, on the user's own file: if it is wrong, everything else may be
// misread, so nothing else is checked.
bool validateSchemaVersion(const proto::Scenario& user, const Checker& root) {
  if (!user.has_schema_version()) {
    root.fail("schema_version", "", std::to_string(kSchemaVersion) + " (every scenario states its schema)");
    return false;
  }
  if (user.schema_version() != kSchemaVersion) {
    root.fail("schema_version", std::to_string(user.schema_version()),
              std::to_string(kSchemaVersion) + " (the schema this ttsim reads)");
    return false;
  }
  return true;
}

// Checks of one section's own fields come first; checks that relate sections (the launcher
// against the table, the serve time against the timeout) run only when the sections they
// use are valid themselves, so one mistake gives one diagnostic.
void validate(const proto::Scenario& s, const Checker& root, const ValidationEnv& env,
              std::vector<Diagnostic>* diags) {

  // study
  {
    const Checker st = root.child("study");
    std::set<std::string> names;
    for (int i = 0; i < s.study().phase_size(); ++i) {
      const Checker ph = st.child("phase", i);
      const auto& p = s.study().phase(i);
      if (p.name().empty()) ph.fail("name", "\"\"", "a non-empty phase name");
      if (!names.insert(p.name()).second) {
        ph.fail("name", "\"" + p.name() + "\"", "a phase name not used before in this study");
      }
      ph.range("trials", 1, 1e7, false, false, "a trial count");
    }
  }

  // engine
  const std::size_t before_engine = diags->size();
  {
    const Checker e = root.child("engine");
    e.range("max_events_per_instant", 1, 1e6, false, false, "an event count");
    e.range("trial_timeout_s", 0, 3600, true, false, "a duration in seconds");
    checkNs(e, "trial_timeout_s");
    e.range("checkpoint_every_events", 1, 1e9, false, false, "an event count");
  }

  const bool engine_ok = diags->size() == before_engine;
  // world
  const std::size_t before_world = diags->size();
  const auto& w = s.world();
  const Checker wc = root.child("world");
  wc.range("gravity_mps2", 0, 100, true, false, "an acceleration in m/s^2");
  const Checker tc = wc.child("table");
  tc.positive("length_m", 10, "a length in m");
  tc.positive("width_m", 10, "a length in m");
  tc.positive("height_m", 3, "a height in m");
  tc.range("distance_m", 0, 10, false, false, "a distance in m");
  tc.positive("net_height_m", 1, "a height in m");
  tc.range("net_overhang_m", 0, 1, false, false, "a length in m");
  wc.range("base_height_m", w.table().height_m(), 10, true, false,
           "a height in m above the table top (world.table.height_m = " +
               Checker::fmt(w.table().height_m()) + ")");
  const Checker bc = wc.child("ball");
  bc.positive("radius_m", 0.5, "a radius in m");
  bc.positive("mass_kg", 1, "a mass in kg");
  bc.range("table_restitution", 0, 1, false, false, "a coefficient of restitution");
  bc.range("rest_speed_mps", 0, 10, false, false, "a speed in m/s");

  const bool world_ok = diags->size() == before_world;
  // Table geometry in the world frame (for cross-section checks).
  const double y_near = -w.table().distance_m();
  const double y_far = y_near - w.table().length_m();
  const double y_net = 0.5 * (y_near + y_far);
  const double half_w = 0.5 * w.table().width_m();
  const double z_top = w.table().height_m() - w.base_height_m();

  // launcher
  {
    const auto& l = s.launcher();
    const Checker lc = root.child("launcher");
    if (l.mode() == proto::Launcher::MODE_UNSPECIFIED) {
      lc.fail("mode", l.has_mode() ? "MODE_UNSPECIFIED" : "",
              "a launcher mode (PAPER_SIMULATION, OSCILLATING_LAUNCHER, FIXED_LAUNCHER, "
              "HUMAN_OPPONENT or UNIFORM_AREA)");
    }
    // position, bounce area and flight time are the inputs of UNIFORM_AREA only.
    const bool aimed = l.mode() == proto::Launcher::UNIFORM_AREA;
    const Checker pc = lc.child("position_m");
    if (aimed && world_ok && !(l.position_m().y() < y_net)) {
      pc.fail("y", Checker::fmt(l.position_m().y()),
              "a launcher on the opponent's side of the net (y < " + Checker::fmt(y_net) +
                  " m, from world.table)");
    }
    if (aimed && world_ok && !(l.position_m().z() > z_top)) {
      pc.fail("z", Checker::fmt(l.position_m().z()),
              "a launcher above the table top (z > " + Checker::fmt(z_top) + " m)");
    }
    const Checker ac = lc.child("bounce_area");
    if (aimed) {
      ac.positive("width_x_m", 10, "a width in m");
      ac.positive("depth_y_m", 10, "a depth in m");
    }
    const auto& a = l.bounce_area();
    const double x0 = a.center_x_m() - 0.5 * a.width_x_m(), x1 = a.center_x_m() + 0.5 * a.width_x_m();
    const double ya = a.center_y_m() - 0.5 * a.depth_y_m(), yb = a.center_y_m() + 0.5 * a.depth_y_m();
    if (aimed && world_ok && (x0 < -half_w || x1 > half_w || ya < y_net || yb > y_near)) {
      std::ostringstream os;
      os << "an area inside the robot's court x in [" << -half_w << ", " << half_w
         << "], y in [" << y_net << ", " << y_near << "] m (from world.table)";
      std::ostringstream v;
      v << "x in [" << x0 << ", " << x1 << "], y in [" << ya << ", " << yb << "]";
      lc.fail("bounce_area", v.str(), os.str());
    }
    const Checker fc = lc.child("flight_time_s");
    if (aimed) {
      fc.positive("min", 5, "a flight time in s");
      fc.positive("max", 5, "a flight time in s");
    }
    if (aimed && l.flight_time_s().min() > l.flight_time_s().max()) {
      fc.fail("max", Checker::fmt(l.flight_time_s().max()),
              "max >= min (" + Checker::fmt(l.flight_time_s().min()) + ")");
    }
    if (engine_ok) {
      lc.range("serve_time_s", 0, s.engine().trial_timeout_s(), false, true,
               "a time in s before engine.trial_timeout_s");
    }
    checkNs(lc, "serve_time_s");
  }

  // referee
  {
    const auto& r = s.referee();
    const Checker rc = root.child("referee");
    rc.positive("missed_distance_m", 100, "a distance in m");
    if (world_ok && r.has_target_y_m() && !(r.target_y_m() >= y_far && r.target_y_m() <= y_net)) {
      rc.fail("target_y_m", Checker::fmt(r.target_y_m()),
              "a target on the opponent's court, y in [" + Checker::fmt(y_far) + ", " +
                  Checker::fmt(y_net) + "] m");
    }
    if (world_ok && r.has_target_x_m() && std::fabs(r.target_x_m()) > half_w) {
      rc.fail("target_x_m", Checker::fmt(r.target_x_m()),
              "a target on the table, |x| <= " + Checker::fmt(half_w) + " m");
    }
  }

  // plugins: unique names, known types or a library, non-negative latency
  {
    std::set<std::string> names = {"launcher", "ball", "cameras", "referee", "tracer", "engine", "arm", "racket", "oracle"};
    for (int i = 0; i < s.plugin_size(); ++i) {
      const auto& p = s.plugin(i);
      const Checker pc = root.child("plugin", i);
      if (p.name().empty()) {
        pc.fail("name", "", "a non-empty instance name");
      } else if (!names.insert(p.name()).second) {
        pc.fail("name", "\"" + p.name() + "\"",
                "a name not used by another plugin or world model");
      }
      if (p.has_library()) {
        if (p.library().empty()) pc.fail("library", "\"\"", "a path to a shared library");
      } else if (p.type().empty()) {
        pc.fail("type", "", "a built-in plugin type, or a `library`");
      } else if (env.has_builtin_plugin && !env.has_builtin_plugin(p.type())) {
        pc.fail("type", "\"" + p.type() + "\"", "the name of a built-in plugin (see `ttsim --help`)");
      }
      if (p.has_latency_s()) {
        pc.range("latency_s", 0, 10, false, false, "a latency in s");
        checkNs(pc, "latency_s");
      }
      for (int j = 0; j < p.subscribe_size(); ++j) {
        if (p.subscribe(j).empty()) pc.fail("subscribe", "\"\"", "a topic name", j);
      }
    }
  }

  // arm: a posture has one angle per joint (the limits are the arm's: checked when it is built)
  if (s.has_arm()) {
    const Checker ac = root.child("arm");
    const auto& q = s.arm().initial_q_rad();
    if (q.size() != 0 && q.size() != 7) {
      ac.fail("initial_q_rad", std::to_string(q.size()) + " values",
              "7 joint angles in rad (or none for the rest posture)");
    }
    for (int j = 0; j < q.size(); ++j) {
      if (!std::isfinite(q.Get(j))) ac.fail("initial_q_rad", Checker::fmt(q.Get(j)), "a finite angle in rad", j);
    }
  }

  // arm.bridge (hw_bridge/PROTOCOL.md): where the agent listens, the link's timeouts, and
  // limits that may only tighten the arm's.
  if (s.arm().backend() == proto::ArmSection::HW_BRIDGE) {
    const Checker ac = root.child("arm");
    if (!s.arm().has_bridge()) {
      ac.fail("bridge", "", "a bridge { ... } section (agent address and control port) for backend HW_BRIDGE");
    } else {
      const Checker bc = ac.child("bridge");
      const auto& b = s.arm().bridge();
      auto ipv4 = [&](const char* field, const std::string& v) {
        int a[4], n = 0;
        char tail = 0;
        const bool ok = std::sscanf(v.c_str(), "%d.%d.%d.%d%n%c", &a[0], &a[1], &a[2], &a[3], &n, &tail) == 4 &&
                        n == static_cast<int>(v.size()) && a[0] >= 0 && a[0] < 256 && a[1] >= 0 &&
                        a[1] < 256 && a[2] >= 0 && a[2] < 256 && a[3] >= 0 && a[3] < 256;
        if (!ok) bc.fail(field, "\"" + v + "\"", "an IPv4 address such as \"127.0.0.1\"");
      };
      if (b.has_agent_host()) ipv4("agent_host", b.agent_host());
      if (b.has_bind_host()) ipv4("bind_host", b.bind_host());
      if (!b.has_control_port() && !b.has_control_port_file()) {
        bc.fail("control_port", "", "the agent's TCP control port, or control_port_file");
      }
      if (b.has_control_port()) bc.range("control_port", 1, 65535, false, false, "a TCP port");
      if (b.has_control_port_file() && b.control_port_file().empty()) {
        bc.fail("control_port_file", "\"\"", "a file path");
      }
      if (b.has_degraded_after_s()) bc.range("degraded_after_s", 0.002, 1.0, false, false, "a time in s");
      if (b.has_fault_after_s()) bc.range("fault_after_s", 0.004, 10.0, false, false, "a time in s");
      if (b.has_degraded_after_s() && b.has_fault_after_s() && !(b.degraded_after_s() < b.fault_after_s())) {
        bc.fail("fault_after_s", Checker::fmt(b.fault_after_s()),
                "a time above degraded_after_s = " + Checker::fmt(b.degraded_after_s()));
      }
      if (b.has_control_timeout_s()) bc.range("control_timeout_s", 0.01, 60.0, false, false, "a time in s");
      if (b.has_arm_timeout_s()) bc.range("arm_timeout_s", 0.01, 600.0, false, false, "a time in s");
      if (b.has_segment_points()) bc.range("segment_points", 1, 8, false, false, "points per command segment");
      struct V {
        const char* name;
        int size;
      };
      for (const V& v : {V{"q_min_rad", b.q_min_rad_size()}, V{"q_max_rad", b.q_max_rad_size()},
                         V{"qd_max_radps", b.qd_max_radps_size()}, V{"tau_max_nm", b.tau_max_nm_size()}}) {
        if (v.size != 0 && v.size != 7) {
          bc.fail(v.name, std::to_string(v.size) + " values", "7 values (one per joint) or none");
        }
      }
      if (s.realtime().enabled()) {
        root.child("realtime").fail("enabled", "true",
                                    "false with arm.backend HW_BRIDGE (the robot's ticks pace the session)");
      }
    }
  }

  // recording
  {
    const Checker rc = root.child("recording");
    rc.range("trace_rate_hz", 0, 10000, false, false, "a rate in Hz (0 = no trace)");
  }

  // realtime: the pacer's period must be a whole number of nanoseconds
  {
    const auto& rt = s.realtime();
    const Checker rc = root.child("realtime");
    if (rt.enabled()) {
      rc.range("rate_hz", 1, 10000, false, false, "a rate in Hz");
      if (rt.rate_hz() > 0 && kNsPerSecond % rt.rate_hz() != 0) {
        rc.fail("rate_hz", std::to_string(rt.rate_hz()),
                "a rate that divides the 1 ns timeline (1e9 / rate_hz an integer)");
      }
    }
  }
}

LoadedScenario finish(const std::string& text, const std::string& label,
                      const ValidationEnv& env) {
  std::vector<Diagnostic> diags;
  proto::Scenario user;
  TextFormat::ParseInfoTree tree;
  if (!parseTextStrict(text, label, &user, &tree, &diags)) throw ScenarioError(diags);

  proto::Scenario merged;
  {
    std::vector<Diagnostic> d;
    if (!parseTextStrict(defaultsLayerText(), "<defaults>", &merged, nullptr, &d)) {
      throw std::logic_error("embedded defaults layer does not parse: " + joinDiagnostics(d));
    }
  }
  merged.MergeFrom(user);
  if (merged.study().phase_size() == 0) {
    auto* p = merged.mutable_study()->add_phase();
    p->set_name("main");
    p->set_trials(10);
  }

  Checker root(label, merged, &tree, "", 1, 1, &diags);
  if (validateSchemaVersion(user, Checker(label, user, &tree, "", 1, 1, &diags))) {
    validate(merged, root, env, &diags);
  }
  if (!diags.empty()) throw ScenarioError(diags);

  LoadedScenario out;
  out.scenario = merged;
  out.path = label;
  out.canonical_text = canonicalText(merged);
  out.sha256 = Sha256::hex(Sha256::of(out.canonical_text));
  return out;
}

}  // namespace

LoadedScenario loadScenarioText(const std::string& text, const std::string& label,
                                const ValidationEnv& env) {
  return finish(text, label, env);
}

LoadedScenario loadScenarioFile(const std::string& path, const ValidationEnv& env) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const std::runtime_error&) {
    throw ScenarioError({{path, 0, 0, "cannot open scenario file"}});
  }
  return finish(text, path, env);
}

LoadedScenario loadDefaultScenario(const ValidationEnv& env) {
  return finish(defaultScenarioText(), "<default>", env);
}

}  // namespace ttsim
