#include "engine/sweep.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "engine/files.h"
#include "engine/sha256.h"

namespace ttsim {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::TextFormat;

std::vector<std::uint64_t> parseSeedList(const std::string& s) {
  std::vector<std::uint64_t> out;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ',')) {
    if (part.empty()) continue;
    std::size_t dash = part.find("..");
    std::size_t skip = 2;
    if (dash == std::string::npos) {
      dash = part.find('-');
      skip = 1;
    }
    try {
      std::size_t used = 0;
      if (dash == std::string::npos) {
        out.push_back(std::stoull(part, &used));
        if (used != part.size()) throw std::invalid_argument("trailing");
      } else {
        const std::string a_s = part.substr(0, dash), b_s = part.substr(dash + skip);
        std::size_t ua = 0, ub = 0;
        const auto a = std::stoull(a_s, &ua), b = std::stoull(b_s, &ub);
        if (ua != a_s.size() || ub != b_s.size() || b < a || b - a > 100000) {
          throw std::invalid_argument("range");
        }
        for (auto x = a; x <= b; ++x) out.push_back(x);
      }
    } catch (const std::exception&) {
      throw std::invalid_argument("'" + part + "': expected N, A-B or A..B with A <= B");
    }
  }
  if (out.empty()) throw std::invalid_argument("'" + s + "': expected at least one seed");
  return out;
}

namespace {

// Set `path` ("a.b[2].c", "plugin[name].x") in `msg` to the text-format `value`.
// Returns an empty string on success, else what was wrong.
std::string assign(Message* msg, const std::string& path, const std::string& value) {
  std::vector<std::string> segs;
  std::stringstream ss(path);
  std::string seg;
  while (std::getline(ss, seg, '.')) segs.push_back(seg);
  if (segs.empty()) return "an empty field path";
  Message* cur = msg;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    std::string name = segs[i], sel;
    const auto lb = name.find('[');
    if (lb != std::string::npos) {
      if (name.back() != ']') return "a closing ']' in '" + segs[i] + "'";
      sel = name.substr(lb + 1, name.size() - lb - 2);
      name = name.substr(0, lb);
    }
    const FieldDescriptor* fd = cur->GetDescriptor()->FindFieldByName(name);
    if (!fd) return "a field of " + cur->GetDescriptor()->full_name() + " (there is no '" + name + "')";
    const Reflection* r = cur->GetReflection();
    const bool last = i + 1 == segs.size();
    if (fd->is_repeated()) {
      if (sel.empty()) return "an element selector [index] or [name] after '" + name + "'";
      if (fd->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE || last) {
        return "a path that ends in a singular field ('" + name + "' is repeated)";
      }
      int idx = -1;
      if (!sel.empty() && sel.find_first_not_of("0123456789") == std::string::npos) {
        idx = std::stoi(sel);
      } else {
        for (int k = 0; k < r->FieldSize(*cur, fd); ++k) {
          const Message& el = r->GetRepeatedMessage(*cur, fd, k);
          const FieldDescriptor* nf = el.GetDescriptor()->FindFieldByName("name");
          if (nf && nf->type() == FieldDescriptor::TYPE_STRING &&
              el.GetReflection()->GetString(el, nf) == sel) {
            idx = k;
          }
        }
      }
      if (idx < 0 || idx >= r->FieldSize(*cur, fd)) {
        return "an existing element of '" + name + "' (no element [" + sel + "] in the base scenario)";
      }
      cur = r->MutableRepeatedMessage(cur, fd, idx);
      continue;
    }
    if (!sel.empty()) return "no selector on the singular field '" + name + "'";
    if (last) {
      if (fd->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
        return "a scalar field at the end of the path ('" + name + "' is a message)";
      }
      if (!TextFormat::ParseFieldValueFromString(value, fd, cur)) {
        return "a value of type " + std::string(fd->type_name()) + " for '" + path + "'";
      }
      return "";
    }
    if (fd->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) {
      return "a message at '" + name + "' (it is a " + fd->type_name() + ")";
    }
    cur = r->MutableMessage(cur, fd);
  }
  return "";
}

std::string canonicalTextOf(const Message& m) {
  std::string out;
  TextFormat::Printer printer;
  printer.PrintToString(m, &out);
  return out;
}

}  // namespace

LoadedSweep loadSweepFile(const std::string& path, const ValidationEnv& env) {
  std::string text;
  try {
    text = readFile(path);
  } catch (const std::exception&) {
    throw ScenarioError({{path, 0, 0, "cannot open sweep file"}});
  }
  std::vector<Diagnostic> diags;
  LoadedSweep out;
  out.path = path;
  TextFormat::ParseInfoTree tree;
  if (!parseTextStrict(text, path, &out.sweep, &tree, &diags)) throw ScenarioError(diags);
  const proto::Sweep& sw = out.sweep;
  const auto* desc = sw.GetDescriptor();
  auto loc = [&](const char* field, int index = -1, const TextFormat::ParseInfoTree* t = nullptr) {
    const auto l = (t ? t : &tree)->GetLocation(desc->FindFieldByName(field), index);
    return std::pair<int, int>(l.line >= 0 ? l.line + 1 : 1, l.line >= 0 ? l.column + 1 : 1);
  };
  auto fail = [&](std::pair<int, int> at, const std::string& m) {
    diags.push_back({path, at.first, at.second, m});
  };
  if (!sw.has_schema_version() || sw.schema_version() != kSchemaVersion) {
    fail(loc("schema_version"), "schema_version" +
                                    (sw.has_schema_version() ? " = " + std::to_string(sw.schema_version()) : std::string()) +
                                    ": expected " + std::to_string(kSchemaVersion));
    throw ScenarioError(diags);
  }
  if (sw.base_scenario().empty()) {
    fail(loc("base_scenario"), "base_scenario: expected the path of a scenario file");
    throw ScenarioError(diags);
  }
  const std::string base_path =
      sw.base_scenario()[0] == '/' ? sw.base_scenario() : dirOf(path) + "/" + sw.base_scenario();
  // The base must be valid on its own; its errors name its own file.
  const LoadedScenario base = loadScenarioFile(base_path, env);
  proto::Scenario user;
  {
    std::vector<Diagnostic> d;
    if (!parseTextStrict(readFile(base_path), base_path, &user, nullptr, &d)) throw ScenarioError(d);
  }

  std::vector<std::uint64_t> seeds;
  if (sw.has_seeds()) {
    try {
      seeds = parseSeedList(sw.seeds());
    } catch (const std::invalid_argument& e) {
      fail(loc("seeds"), std::string("seeds = \"") + sw.seeds() + "\": expected seeds such as 1-10: " + e.what());
    }
  } else {
    seeds.push_back(base.scenario.seed());
  }
  const proto::Sweep::Mode mode = sw.mode() == proto::Sweep::MODE_UNSPECIFIED ? proto::Sweep::GRID : sw.mode();
  const auto* pdesc = proto::SweepParameter::descriptor();
  std::size_t list_len = 0;
  for (int i = 0; i < sw.parameter_size(); ++i) {
    const auto& p = sw.parameter(i);
    const auto* pt = tree.GetTreeForNested(desc->FindFieldByName("parameter"), i);
    auto ploc = [&](const char* f, int idx = -1) {
      if (!pt) return loc("parameter", i);
      const auto l = pt->GetLocation(pdesc->FindFieldByName(f), idx);
      return l.line >= 0 ? std::pair<int, int>(l.line + 1, l.column + 1) : loc("parameter", i);
    };
    if (p.value_size() == 0) {
      fail(ploc("field"), "parameter[" + std::to_string(i) + "]: expected at least one value");
      continue;
    }
    // Check the path and every value against the base scenario.
    for (int j = 0; j < p.value_size(); ++j) {
      proto::Scenario probe = user;
      const std::string err = assign(&probe, p.field(), p.value(j));
      if (!err.empty()) {
        const bool value_problem = err.rfind("a value of type", 0) == 0;
        fail(value_problem ? ploc("value", j) : ploc("field"),
             "parameter[" + std::to_string(i) + "]." + (value_problem ? "value[" + std::to_string(j) + "] = \"" + p.value(j) + "\""
                                                                      : "field = \"" + p.field() + "\"") +
                 ": expected " + err);
        break;
      }
    }
    if (mode == proto::Sweep::LIST) {
      if (i == 0) list_len = static_cast<std::size_t>(p.value_size());
      if (static_cast<std::size_t>(p.value_size()) != list_len) {
        fail(ploc("field"), "parameter[" + std::to_string(i) + "]: expected " +
                                std::to_string(list_len) + " values (mode LIST pairs the i-th values), got " +
                                std::to_string(p.value_size()));
      }
    }
  }
  if (!diags.empty()) throw ScenarioError(diags);

  // Expand: GRID is the cartesian product, the first parameter varying slowest.
  std::vector<std::vector<int>> combos;
  if (sw.parameter_size() == 0) {
    combos.push_back({});
  } else if (mode == proto::Sweep::LIST) {
    for (std::size_t k = 0; k < list_len; ++k) combos.push_back(std::vector<int>(sw.parameter_size(), static_cast<int>(k)));
  } else {
    std::vector<int> idx(sw.parameter_size(), 0);
    for (;;) {
      combos.push_back(idx);
      int d = sw.parameter_size() - 1;
      while (d >= 0 && ++idx[d] == sw.parameter(d).value_size()) idx[d--] = 0;
      if (d < 0) break;
    }
  }
  std::map<std::string, std::uint32_t> seen;
  for (const auto& combo : combos) {
    SweepSettingX s;
    s.index = static_cast<std::uint32_t>(out.settings.size());
    proto::Scenario expanded = user;
    for (int i = 0; i < sw.parameter_size(); ++i) {
      const std::string& v = sw.parameter(i).value(combo[i]);
      assign(&expanded, sw.parameter(i).field(), v);
      s.assignment.push_back(sw.parameter(i).field() + "=" + v);
    }
    std::string label = path + " setting " + std::to_string(s.index);
    try {
      s.scenario = loadScenarioText(canonicalText(expanded), label, env);
    } catch (const ScenarioError& e) {
      std::string what;
      for (const auto& a : s.assignment) what += (what.empty() ? "" : ", ") + a;
      // The expanded text is generated; name the assignment and the first problem.
      std::string inner = e.diagnostics().front().message;
      fail(loc("parameter", 0), "setting " + std::to_string(s.index) + " (" + what + "): " + inner);
      continue;
    }
    s.scenario.path = base_path;
    s.id = s.scenario.sha256.substr(0, 12);
    if (seen.count(s.id)) {
      fail(loc("parameter", 0), "setting " + std::to_string(s.index) +
                                    ": expected settings that differ; it expands to the same scenario as setting " +
                                    std::to_string(seen[s.id]));
      continue;
    }
    seen[s.id] = s.index;
    out.settings.push_back(std::move(s));
  }
  if (!diags.empty()) throw ScenarioError(diags);

  out.sha256 = Sha256::hex(Sha256::of(canonicalTextOf(sw)));
  out.plan.set_sweep_path(path);
  out.plan.set_sweep_sha256(out.sha256);
  for (const auto& s : out.settings) {
    auto* ps = out.plan.add_setting();
    ps->set_index(s.index);
    ps->set_id(s.id);
    ps->set_scenario_sha256(s.scenario.sha256);
    for (const auto& a : s.assignment) ps->add_assignment(a);
    for (auto seed : seeds) {
      auto* r = out.plan.add_run();
      r->set_id(s.id + "-s" + std::to_string(seed));
      r->set_setting(s.index);
      r->set_seed(seed);
    }
  }
  return out;
}

std::string runDir(const std::string& out_dir, const std::string& run_id) {
  return out_dir + "/runs/" + run_id;
}

RunState runState(const LoadedSweep& sw, const proto::SweepRun& run, const std::string& out) {
  const std::string d = runDir(out, run.id());
  if (fileExists(d + "/summary.json")) {
    proto::Manifest m;
    try {
      if (google::protobuf::util::JsonStringToMessage(readFile(d + "/manifest.json"), &m).ok() &&
          m.scenario_sha256() == sw.settingOf(run).scenario.sha256 && m.seed() == run.seed()) {
        return RunState::kDone;
      }
    } catch (const std::exception&) {
    }
    return RunState::kFailed;  // outputs that do not belong to this sweep: redo
  }
  if (fileExists(d + "/FAILED")) return RunState::kFailed;
  if (fileExists(d + "/checkpoint.pb")) return RunState::kPartial;
  return RunState::kMissing;
}

std::vector<std::string> allRunIds(const LoadedSweep& sw) {
  std::vector<std::string> ids;
  for (const auto& r : sw.plan.run()) ids.push_back(r.id());
  return ids;
}

std::vector<std::string> pendingRunIds(const LoadedSweep& sw, const std::string& out) {
  std::vector<std::string> ids;
  for (const auto& r : sw.plan.run()) {
    if (runState(sw, r, out) != RunState::kDone) ids.push_back(r.id());
  }
  return ids;
}

SweepProgress runSweepRuns(const LoadedSweep& sw, const std::vector<std::string>& ids,
                           const std::string& out, unsigned threads,
                           const SimulationBuilder& build, const ValidationEnv& env,
                           const std::function<void(std::uint32_t, std::uint32_t)>& progress,
                           bool write_plan) {
  makeDirs(out + "/runs");
  // The plan is written by whoever starts the sweep; Slurm array tasks find it in place.
  if (write_plan) writeFileAtomic(out + "/sweep.json", toJson(sw.plan));
  std::map<std::string, const proto::SweepRun*> by_id;
  for (const auto& r : sw.plan.run()) by_id[r.id()] = &r;
  std::vector<const proto::SweepRun*> todo;
  for (const auto& id : ids) {
    auto it = by_id.find(id);
    if (it == by_id.end()) throw std::runtime_error("run '" + id + "' is not part of " + sw.path);
    todo.push_back(it->second);
  }
  SweepProgress prog;
  std::atomic<std::uint32_t> ran{0}, skipped{0}, failed{0}, done{0};
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next++;
      if (i >= todo.size()) return;
      const proto::SweepRun& r = *todo[i];
      const std::string d = runDir(out, r.id());
      const RunState st = runState(sw, r, out);
      if (st == RunState::kDone) {
        ++skipped;
      } else {
        try {
          std::remove((d + "/FAILED").c_str());
          StudyOptions o;
          o.seed = r.seed();
          o.max_trials = sw.sweep.trials();
          o.out_dir = d;
          if (st == RunState::kPartial) {
            try {
              resumeStudy(d, build, env, o);
            } catch (const std::exception&) {
              runStudy(sw.settingOf(r).scenario, build, o);  // unusable checkpoint: start over
            }
          } else {
            runStudy(sw.settingOf(r).scenario, build, o);
          }
          ++ran;
        } catch (const std::exception& e) {
          makeDirs(d);
          std::ofstream(d + "/FAILED") << e.what() << "\n";
          ++failed;
        }
      }
      if (progress) progress(++done, static_cast<std::uint32_t>(todo.size()));
    }
  };
  const unsigned n = std::max(1u, std::min<unsigned>(threads, static_cast<unsigned>(todo.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  prog.ran = ran;
  prog.skipped = skipped;
  prog.failed = failed;
  return prog;
}

std::string writeSlurmScript(const LoadedSweep& sw, const std::string& out,
                             const std::string& ttsim_binary) {
  const auto pending = pendingRunIds(sw, out);
  if (pending.empty()) return "";
  makeDirs(out + "/slurm/logs");
  // Array tasks may start in another working directory: every path in the script is absolute.
  auto absolute = [](const std::string& p) {
    char buf[PATH_MAX];
    return ::realpath(p.c_str(), buf) ? std::string(buf) : p;
  };
  makeDirs(out + "/runs");
  writeFileAtomic(out + "/sweep.json", toJson(sw.plan));
  // A new generation per submission: earlier lists stay valid for jobs still running.
  int gen = 0;
  while (fileExists(out + "/slurm/tasks-" + std::to_string(gen) + ".txt")) ++gen;
  const std::string list = absolute(out) + "/slurm/tasks-" + std::to_string(gen) + ".txt";
  const std::string out_abs = absolute(out), sweep_abs = absolute(sw.path);
  const auto& cfg = sw.sweep.slurm();
  const std::size_t per = std::max<std::uint32_t>(1, cfg.runs_per_task());
  std::ostringstream tasks;
  std::size_t n_tasks = 0;
  for (std::size_t i = 0; i < pending.size(); i += per, ++n_tasks) {
    for (std::size_t j = i; j < std::min(pending.size(), i + per); ++j) {
      tasks << (j > i ? " " : "") << pending[j];
    }
    tasks << "\n";
  }
  writeFileAtomic(list, tasks.str());
  const std::string bin = cfg.ttsim().empty() ? ttsim_binary : cfg.ttsim();
  std::ostringstream sh;
  sh << "#!/bin/bash\n"
     << "# Generated by `ttsim sweep " << sw.path << " --slurm " << out << "`: " << pending.size()
     << " pending runs in " << n_tasks << " array tasks.\n"
     << "#SBATCH --job-name=ttsim-" << (sw.sweep.name().empty() ? "sweep" : sw.sweep.name()) << "\n"
     << "#SBATCH --array=0-" << n_tasks - 1 << "\n"
     << "#SBATCH --output=" << out_abs << "/slurm/logs/%A_%a.out\n"
     << "#SBATCH --ntasks=1\n"
     << "#SBATCH --cpus-per-task=" << std::max<std::uint32_t>(1, cfg.cpus_per_task()) << "\n";
  if (!cfg.time_limit().empty()) sh << "#SBATCH --time=" << cfg.time_limit() << "\n";
  if (!cfg.mem().empty()) sh << "#SBATCH --mem=" << cfg.mem() << "\n";
  if (!cfg.partition().empty()) sh << "#SBATCH --partition=" << cfg.partition() << "\n";
  if (!cfg.account().empty()) sh << "#SBATCH --account=" << cfg.account() << "\n";
  for (const auto& x : cfg.extra_sbatch()) sh << "#SBATCH " << x << "\n";
  sh << "set -euo pipefail\n"
     << "exec \"" << bin << "\" sweep \"" << sweep_abs << "\" --task \"$SLURM_ARRAY_TASK_ID\" --task-list \""
     << list << "\" --out \"" << out_abs << "\"\n";
  const std::string script = out + "/slurm/sweep-" + std::to_string(gen) + ".sbatch";
  writeFileAtomic(script, sh.str());
  ::chmod(script.c_str(), 0755);
  return script;
}

std::vector<std::string> taskRunIds(const std::string& list, std::uint32_t task) {
  std::istringstream in(readFile(list));
  std::string line;
  for (std::uint32_t i = 0; std::getline(in, line); ++i) {
    if (i == task) {
      std::vector<std::string> ids;
      std::istringstream ls(line);
      std::string id;
      while (ls >> id) ids.push_back(id);
      return ids;
    }
  }
  throw std::runtime_error(list + ": no line for array task " + std::to_string(task));
}

double studentT975(unsigned dof) {
  static const double kT[] = {0,      12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646,
                              2.3060, 2.2622,  2.2281, 2.2010, 2.1788, 2.1604, 2.1448, 2.1314,
                              2.1199, 2.1098,  2.1009, 2.0930, 2.0860, 2.0796, 2.0739, 2.0687,
                              2.0639, 2.0595,  2.0555, 2.0518, 2.0484, 2.0452, 2.0423};
  if (dof == 0) throw std::invalid_argument("studentT975: dof must be >= 1");
  if (dof <= 30) return kT[dof];
  // Cornish-Fisher expansion around the normal quantile; < 1e-4 off for dof > 30.
  const double z = 1.959963984540054, n = dof;
  return z + (z * z * z + z) / (4 * n) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * n * n);
}

proto::MergedTable mergeSweep(const std::string& out, const ValidationEnv&) {
  proto::SweepPlan plan;
  if (!google::protobuf::util::JsonStringToMessage(readFile(out + "/sweep.json"), &plan).ok()) {
    throw std::runtime_error(out + "/sweep.json: not a sweep plan");
  }
  proto::MergedTable table;
  table.set_sweep_sha256(plan.sweep_sha256());
  std::vector<std::string> missing;
  for (const auto& st : plan.setting()) {
    auto* ms = table.add_setting();
    ms->set_id(st.id());
    for (const auto& a : st.assignment()) ms->add_assignment(a);
    // Metric name → (seed, value), in plan (seed) order.
    std::vector<std::pair<std::string, std::vector<std::pair<std::uint64_t, double>>>> metrics;
    auto add = [&](const std::string& name, std::uint64_t seed, double v) {
      for (auto& [n, vals] : metrics) {
        if (n == name) {
          vals.emplace_back(seed, v);
          return;
        }
      }
      metrics.push_back({name, {{seed, v}}});
    };
    std::uint32_t runs = 0;
    for (const auto& r : plan.run()) {
      if (r.setting() != st.index()) continue;
      const std::string d = runDir(out, r.id());
      if (!fileExists(d + "/summary.json")) {
        missing.push_back(r.id());
        continue;
      }
      proto::Manifest m;
      proto::Summary s;
      if (!google::protobuf::util::JsonStringToMessage(readFile(d + "/manifest.json"), &m).ok() ||
          !google::protobuf::util::JsonStringToMessage(readFile(d + "/summary.json"), &s).ok()) {
        throw std::runtime_error(d + ": unreadable manifest.json or summary.json");
      }
      if (m.scenario_sha256() != st.scenario_sha256() || m.seed() != r.seed()) {
        throw std::runtime_error("run " + r.id() + ": its manifest (scenario " +
                                 m.scenario_sha256().substr(0, 12) + ", seed " +
                                 std::to_string(m.seed()) + ") does not match the sweep (scenario " +
                                 st.scenario_sha256().substr(0, 12) + ", seed " +
                                 std::to_string(r.seed()) + ")");
      }
      ++runs;
      add("success_rate", r.seed(), s.success_rate());
      add("mean_landing_error_m", r.seed(), s.mean_landing_error_m());
      add("trials", r.seed(), s.trials());
      for (const auto& p : s.phase()) {
        add("phase." + p.name() + ".success_rate", r.seed(), p.success_rate());
        add("phase." + p.name() + ".mean_landing_error_m", r.seed(), p.mean_landing_error_m());
        add("phase." + p.name() + ".mean_reward", r.seed(), p.mean_reward());
      }
    }
    ms->set_runs(runs);
    for (auto& [name, vals] : metrics) {
      auto* mm = ms->add_metric();
      mm->set_name(name);
      double sum = 0;
      for (auto& [seed, v] : vals) {
        mm->add_seed(seed);
        mm->add_value(v);
        sum += v;
      }
      const double n = static_cast<double>(vals.size());
      const double mean = sum / n;
      double half = 0;
      if (vals.size() > 1) {
        double ss = 0;
        for (auto& [seed, v] : vals) ss += (v - mean) * (v - mean);
        half = studentT975(static_cast<unsigned>(vals.size() - 1)) * std::sqrt(ss / (n - 1) / n);
      }
      mm->set_mean(mean);
      mm->set_ci95_low(mean - half);
      mm->set_ci95_high(mean + half);
    }
  }
  if (!missing.empty()) {
    std::string m = std::to_string(missing.size()) + " runs have no summary yet:";
    for (std::size_t i = 0; i < std::min<std::size_t>(missing.size(), 10); ++i) m += " " + missing[i];
    throw std::runtime_error(out + ": " + m);
  }
  // merged.csv: one row per (setting, metric).
  std::ostringstream csv;
  csv << "setting,assignment,metric,runs,mean,ci95_low,ci95_high,per_seed\n";
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return std::string(buf);
  };
  for (const auto& s : table.setting()) {
    std::string assign;
    for (const auto& a : s.assignment()) assign += (assign.empty() ? "" : ";") + a;
    for (const auto& m : s.metric()) {
      csv << s.id() << ",\"" << assign << "\"," << m.name() << "," << s.runs() << ","
          << num(m.mean()) << "," << num(m.ci95_low()) << "," << num(m.ci95_high()) << ",\"";
      for (int i = 0; i < m.seed_size(); ++i) csv << (i ? ";" : "") << m.seed(i) << ":" << num(m.value(i));
      csv << "\"\n";
    }
  }
  writeFileAtomic(out + "/merged.csv", csv.str());
  writeFileAtomic(out + "/merged.json", toJson(table));
  return table;
}

}  // namespace ttsim
