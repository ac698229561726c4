#include "engine/study.h"

#include <google/protobuf/util/json_util.h>
#include <openssl/crypto.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/files.h"
#include "engine/pacer.h"
#include "engine/plugin_registry.h"
#include "engine/recorder.h"
#include "engine_build_info.h"
#include "engine/sha256.h"

namespace ttsim {

std::string ttsimVersion() { return TTSIM_VERSION; }
std::string buildFlags() { return TTSIM_BUILD_FLAGS; }

std::vector<std::pair<std::string, std::string>> libraryVersions() {
  return {
      {"ttsim", TTSIM_VERSION},
      {"sundials", TTSIM_SUNDIALS_VERSION},
      {"simbody", TTSIM_SIMBODY_VERSION},
      {"fcl", TTSIM_FCL_VERSION},
      {"eigen", TTSIM_EIGEN_VERSION},
      {"protobuf", google::protobuf::internal::VersionString(GOOGLE_PROTOBUF_VERSION)},
      {"openssl", OpenSSL_version(OPENSSL_VERSION)},
      {"zlib", zlibVersion()},
      {"compiler", TTSIM_COMPILER},
  };
}

proto::Manifest runManifest(const LoadedScenario& sc, std::uint64_t seed) {
  proto::Manifest m;
  m.set_ttsim_version(ttsimVersion());
  m.set_scenario_path(sc.path);
  m.set_scenario_text(sc.canonical_text);
  m.set_scenario_sha256(sc.sha256);
  m.set_seed(seed);
  m.set_build_flags(buildFlags());
  m.set_log_format_version(kLogFormatVersion);
  for (auto& [k, v] : libraryVersions()) {
    auto* l = m.add_library();
    l->set_name(k);
    l->set_version(v);
  }
  return m;
}

SimulationConfig simulationConfig(const proto::Scenario& s, std::uint64_t seed) {
  SimulationConfig c;
  c.seed = seed;
  c.max_events_per_instant = s.engine().max_events_per_instant();
  c.trial_timeout_ns = secondsToNs(s.engine().trial_timeout_s());
  c.checkpoint_every_events = s.engine().checkpoint_every_events();
  return c;
}

std::vector<PlannedTrial> planTrials(const proto::Scenario& s, std::uint32_t max_trials) {
  std::vector<PlannedTrial> out;
  for (const auto& ph : s.study().phase()) {
    for (std::uint32_t i = 0; i < ph.trials(); ++i) {
      if (max_trials && out.size() >= max_trials) return out;
      out.push_back({ph.name(), ph.learning()});
    }
  }
  return out;
}

namespace {

std::string bytesOf(const Sha256::Digest& d) {
  return std::string(reinterpret_cast<const char*>(d.data()), d.size());
}

// Run digest: a chain over trial digests, so its state at a trial boundary is 32 bytes.
//   h_0 = SHA-256("ttsim-run-v1" | scenario sha | seed),  h_i = SHA-256(h_{i-1} | d_i)
std::string chainStart(const LoadedScenario& sc, std::uint64_t seed) {
  Sha256 h;
  h.update(std::string_view("ttsim-run-v1"));
  h.update(sc.sha256);
  h.updateU64(seed);
  return bytesOf(h.finish());
}
std::string chainNext(const std::string& prev, const std::string& trial_digest) {
  Sha256 h;
  h.update(prev);
  h.update(trial_digest);
  return bytesOf(h.finish());
}

const char* outcomeName(proto::Outcome o) { return proto::Outcome_Name(o).c_str(); }

std::string csvHeader() {
  return "trial,phase,outcome,success,serve_landing_x_m,serve_landing_y_m,return_landing_x_m,"
         "return_landing_y_m,landing_error_m,reward,sim_time_s,events,digest,metrics\n";
}

std::string fmtNum(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string csvRow(const proto::TrialRecord& r) {
  std::ostringstream os;
  auto opt = [&](bool has, double v) { return has ? fmtNum(v) : std::string(); };
  os << r.index() << "," << r.phase() << "," << outcomeName(r.outcome()) << ","
     << (r.success() ? 1 : 0) << "," << opt(r.has_serve_landing_m(), r.serve_landing_m().x())
     << "," << opt(r.has_serve_landing_m(), r.serve_landing_m().y()) << ","
     << opt(r.has_return_landing_m(), r.return_landing_m().x()) << ","
     << opt(r.has_return_landing_m(), r.return_landing_m().y()) << ","
     << fmtNum(r.landing_error_m()) << "," << fmtNum(r.reward()) << "," << fmtNum(r.sim_time_s())
     << "," << r.event_count() << "," << Sha256::hex(r.digest()) << ",";
  // The trial's metrics as name=value pairs, in the order they were reported.
  for (int i = 0; i < r.metric_size(); ++i) {
    os << (i ? ";" : "") << r.metric(i).name() << "=" << fmtNum(r.metric(i).value());
  }
  os << "\n";
  return os.str();
}

struct Aggregate {
  struct P {
    std::string name;
    std::uint32_t n = 0, success = 0;
    double err = 0, reward = 0;
  };
  std::vector<P> phases;
  P total;
  void add(const proto::TrialRecord& r) {
    P* p = nullptr;
    for (auto& q : phases) {
      if (q.name == r.phase()) p = &q;
    }
    if (!p) {
      phases.push_back({r.phase()});
      p = &phases.back();
    }
    for (P* q : {p, &total}) {
      ++q->n;
      q->success += r.success() ? 1 : 0;
      q->err += r.landing_error_m();
      q->reward += r.reward();
    }
  }
};

void fillPhase(const Aggregate::P& p, double* success_rate, double* err) {
  *success_rate = p.n ? static_cast<double>(p.success) / p.n : 0.0;
  *err = p.n ? p.err / p.n : 0.0;
}

// Paces simulated time to the wall clock: at each tick of its grid it sleeps until the wall
// time that corresponds (absolute deadlines from the trial's start). It touches no
// simulation state; its ticks are ordinary events, so paced and unpaced runs of a paced
// scenario have the same digest.
class PacerComponent final : public Component {
 public:
  PacerComponent(std::uint32_t rate_hz, bool pace)
      : Component("realtime_pacer"), rate_hz_(rate_hz), pace_(pace),
        pacer_(clock_, kNsPerSecond / rate_hz) {}
  void onTrialStart(EngineContext& ctx) override {
    if (pace_) pacer_.start(/*keep_stats=*/started_);
    started_ = true;
    ctx.schedulePeriodic(rate_hz_, 1, 0, Phase::kRecord, [this](EngineContext& c) {
      if (pace_ && c.now() > 0) pacer_.wait();
    });
  }
  const RealtimePacer::Report& report() const { return pacer_.report(); }
  bool paced() const { return pace_; }

 private:
  std::uint32_t rate_hz_;
  bool pace_;
  bool started_ = false;
  MonotonicClock clock_;
  RealtimePacer pacer_;
};

// Everything one study run holds while it goes.
struct Run {
  const LoadedScenario& sc;
  const SimulationBuilder& build;
  StudyOptions opt;
  std::vector<PlannedTrial> plan;
  Simulation sim;
  std::string chain;
  Aggregate agg;
  std::uint64_t events = 0;
  double sim_time_s = 0;
  std::optional<LogWriter> log;
  std::FILE* csv = nullptr;
  std::uint64_t csv_bytes = 0;
  PacerComponent* pacer = nullptr;

  Run(const LoadedScenario& s, const SimulationBuilder& b, StudyOptions o)
      : sc(s), build(b), opt(std::move(o)), plan(planTrials(s.scenario, opt.max_trials)),
        sim(simulationConfig(s.scenario, opt.seed)) {
    build(sim, sc);
    if (sc.scenario.realtime().enabled()) {
      pacer = &sim.add(std::make_unique<PacerComponent>(sc.scenario.realtime().rate_hz(), opt.pace));
    }
    sim.assemble();
    chain = chainStart(sc, opt.seed);
  }
  ~Run() {
    if (csv) std::fclose(csv);
  }

  std::string path(const char* f) const { return opt.out_dir + "/" + f; }

  proto::Manifest manifest() const {
    proto::Manifest m = runManifest(sc, opt.seed);
    m.set_trials(static_cast<std::uint32_t>(plan.size()));
    for (const auto& p : sc.scenario.plugin()) {
      if (p.has_library()) {
        // Resolved as the registry resolves it: relative paths are from the scenario's folder.
        const std::string lib = !p.library().empty() && p.library()[0] != '/'
                                    ? dirOf(sc.path) + "/" + p.library()
                                    : p.library();
        m.add_plugin_library_sha256(p.name() + "=" + (fileExists(lib) ? fileSha256(lib) : "missing"));
      }
    }
    return m;
  }

  void openFresh() {
    if (opt.out_dir.empty()) return;
    makeDirs(opt.out_dir);
    log.emplace(LogWriter::create(path("log.ttlog")));
    proto::LogRecord rec;
    *rec.mutable_manifest() = manifest();
    log->append(rec);
    // The manifest also as JSON, for people and scripts.
    writeFileAtomic(path("manifest.json"), toJson(rec.manifest()));
    csv = std::fopen(path("trials.csv").c_str(), "wb");
    if (!csv) throw std::runtime_error(path("trials.csv") + ": cannot write");
    const std::string h = csvHeader();
    std::fwrite(h.data(), 1, h.size(), csv);
    std::fflush(csv);
    csv_bytes = h.size();
    std::remove(path("checkpoint.pb").c_str());
    writeCheckpoint(0);
  }

  void writeCheckpoint(std::uint32_t next_trial) {
    if (opt.out_dir.empty()) return;
    proto::Checkpoint cp;
    cp.set_next_trial(next_trial);
    cp.set_chain_digest(chain);
    cp.set_log_bytes(log->size());
    cp.set_csv_bytes(csv_bytes);
    cp.set_scenario_sha256(sc.sha256);
    cp.set_seed(opt.seed);
    cp.set_events(events);
    cp.set_sim_time_s(sim_time_s);
    for (const auto& c : sim.components()) {
      auto* cs = cp.add_component();
      cs->set_name(c->name());
      cs->set_state(c->saveState());
    }
    std::string bytes;
    cp.SerializeToString(&bytes);
    writeFileAtomic(path("checkpoint.pb"), bytes);
  }

  StudyResult go(std::uint32_t first) {
    const auto wall0 = std::chrono::steady_clock::now();
    auto last_checkpoint = wall0;
    std::uint32_t ran = 0;
    bool completed = true;
    for (std::uint32_t i = first; i < plan.size(); ++i) {
      if (opt.stop_after && ran >= opt.stop_after) {
        completed = false;
        break;
      }
      proto::TrialRecord rec;
      const TrialStats st = sim.runTrial(i, rec, plan[i].phase, plan[i].learning);
      events += st.events;
      sim_time_s += rec.sim_time_s();
      chain = chainNext(chain, rec.digest());
      agg.add(rec);
      if (log) {
        proto::LogRecord lr;
        *lr.mutable_trial() = rec;
        log->append(lr);
        const std::string row = csvRow(rec);
        if (std::fwrite(row.data(), 1, row.size(), csv) != row.size() || std::fflush(csv) != 0) {
          throw std::runtime_error(path("trials.csv") + ": write failed");
        }
        csv_bytes += row.size();
        const auto now = std::chrono::steady_clock::now();
        const bool last = i + 1 == plan.size() || (opt.stop_after && ran + 1 >= opt.stop_after);
        if (last || std::chrono::duration<double>(now - last_checkpoint).count() >=
                        opt.checkpoint_interval_s) {
          writeCheckpoint(i + 1);
          last_checkpoint = now;
        }
      }
      if (opt.on_trial) opt.on_trial(rec);
      ++ran;
      if (opt.progress) opt.progress(i + 1, static_cast<std::uint32_t>(plan.size()));
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    StudyResult res;
    res.completed = completed;
    res.digest_hex = Sha256::hex(chain);
    proto::Summary& s = res.summary;
    s.set_scenario(sc.scenario.name().empty() ? sc.path : sc.scenario.name());
    s.set_scenario_sha256(sc.sha256);
    s.set_seed(opt.seed);
    s.set_trials(agg.total.n);
    double sr, err;
    fillPhase(agg.total, &sr, &err);
    s.set_success_rate(sr);
    s.set_mean_landing_error_m(err);
    s.set_digest(res.digest_hex);
    s.set_sim_time_s(sim_time_s);
    s.set_wall_time_s(wall);
    s.set_events(events);
    s.set_events_per_second(wall > 0 ? static_cast<double>(events) / wall : 0.0);
    for (const auto& p : agg.phases) {
      auto* ps = s.add_phase();
      ps->set_name(p.name);
      ps->set_trials(p.n);
      fillPhase(p, &sr, &err);
      ps->set_success_rate(sr);
      ps->set_mean_landing_error_m(err);
      ps->set_mean_reward(p.n ? p.reward / p.n : 0.0);
    }
    if (pacer && pacer->paced()) {
      const auto& rep = pacer->report();
      auto* rt = s.mutable_realtime();
      rt->set_cycles(rep.cycles);
      rt->set_overruns(rep.overruns);
      rt->set_missed_releases(rep.missed_releases);
      rt->set_work_mean_us(rep.work.mean() / 1e3);
      rt->set_work_p99_us(static_cast<double>(rep.work.quantile(0.99)) / 1e3);
      rt->set_work_max_us(static_cast<double>(rep.work.max()) / 1e3);
      rt->set_lateness_mean_us(rep.lateness.mean() / 1e3);
      rt->set_lateness_p99_us(static_cast<double>(rep.lateness.quantile(0.99)) / 1e3);
      rt->set_lateness_max_us(static_cast<double>(rep.lateness.max()) / 1e3);
    }
    if (!opt.out_dir.empty() && completed) {
      writeFileAtomic(path("summary.json"), toJson(s, /*print_defaults=*/true));
    }
    return res;
  }
};

}  // namespace

StudyResult runStudy(const LoadedScenario& scenario, const SimulationBuilder& build,
                     const StudyOptions& options) {
  Run run(scenario, build, options);
  run.openFresh();
  return run.go(0);
}

namespace {

proto::Manifest readManifest(const LogReadResult& lr, const std::string& path) {
  if (lr.records.empty() || !lr.records.front().has_manifest()) {
    throw std::runtime_error(path + ": no run manifest (" + lr.report() + ")");
  }
  return lr.records.front().manifest();
}

}  // namespace

StudyResult resumeStudy(const std::string& dir, const SimulationBuilder& build,
                        const ValidationEnv& env, StudyOptions options) {
  const std::string log_path = dir + "/log.ttlog";
  const LogReadResult lr = readLog(log_path);
  const proto::Manifest m = readManifest(lr, log_path);

  proto::Checkpoint cp;
  if (!fileExists(dir + "/checkpoint.pb") || !cp.ParseFromString(readFile(dir + "/checkpoint.pb"))) {
    throw std::runtime_error(dir + ": no readable checkpoint.pb to resume from");
  }
  LoadedScenario sc = loadScenarioText(m.scenario_text(), m.scenario_path(), env);
  sc.path = m.scenario_path();
  if (sc.sha256 != cp.scenario_sha256() || sc.sha256 != m.scenario_sha256()) {
    throw std::runtime_error(dir + ": checkpoint and manifest disagree on the scenario");
  }
  if (cp.log_bytes() > lr.valid_prefix_bytes) {
    throw std::runtime_error(dir + ": log.ttlog is damaged before the checkpoint (" +
                             lr.report() + ")");
  }
  options.seed = m.seed();
  options.out_dir = dir;
  // The plan is fixed by the manifest's trial count.
  options.max_trials = m.trials();

  Run run(sc, build, options);
  // Restore component state and the running totals.
  if (static_cast<std::size_t>(cp.component_size()) != run.sim.components().size()) {
    throw std::runtime_error(dir + ": checkpoint has a different set of components");
  }
  for (int i = 0; i < cp.component_size(); ++i) {
    const auto& c = run.sim.components()[i];
    if (c->name() != cp.component(i).name()) {
      throw std::runtime_error(dir + ": checkpoint component " + cp.component(i).name() +
                               " does not match " + c->name());
    }
    c->loadState(cp.component(i).state());
  }
  run.chain = cp.chain_digest();
  run.events = cp.events();
  run.sim_time_s = cp.sim_time_s();
  for (const auto& r : lr.records) {
    if (r.has_trial() && r.trial().index() < cp.next_trial()) run.agg.add(r.trial());
  }
  run.log.emplace(LogWriter::resume(log_path, cp.log_bytes()));
  if (::truncate((dir + "/trials.csv").c_str(), static_cast<off_t>(cp.csv_bytes())) != 0) {
    throw std::runtime_error(dir + "/trials.csv: cannot truncate for resume");
  }
  run.csv = std::fopen((dir + "/trials.csv").c_str(), "ab");
  if (!run.csv) throw std::runtime_error(dir + "/trials.csv: cannot open");
  run.csv_bytes = cp.csv_bytes();
  return run.go(cp.next_trial());
}

ReplayResult replayLog(const std::string& log_path, const SimulationBuilder& build,
                       const ValidationEnv& env) {
  ReplayResult out;
  const LogReadResult lr = readLog(log_path);
  const proto::Manifest m = readManifest(lr, log_path);
  LoadedScenario sc = loadScenarioText(m.scenario_text(), m.scenario_path(), env);
  sc.path = m.scenario_path();
  if (sc.sha256 != m.scenario_sha256()) {
    out.message = "the recorded scenario's hash does not match its text";
    return out;
  }
  std::vector<const proto::TrialRecord*> recorded;
  for (const auto& r : lr.records) {
    if (r.has_trial()) recorded.push_back(&r.trial());
  }
  Simulation sim(simulationConfig(sc.scenario, m.seed()));
  build(sim, sc);
  if (sc.scenario.realtime().enabled()) {
    sim.add(std::make_unique<PacerComponent>(sc.scenario.realtime().rate_hz(), false));
  }
  sim.assemble();
  const auto plan = planTrials(sc.scenario, m.trials());
  std::ostringstream msg;
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const proto::TrialRecord& want = *recorded[i];
    if (want.index() >= plan.size()) {
      msg << "recorded trial " << want.index() << " is beyond the study's " << plan.size()
          << " trials";
      out.message = msg.str();
      return out;
    }
    if (want.index() != i) {
      msg << "log is missing trial " << i << " (" << lr.report() << ")";
      out.message = msg.str();
      return out;
    }
    proto::TrialRecord got;
    for (const auto& c : sim.components()) c->prepareReplay(want);
    sim.runTrial(want.index(), got, plan[i].phase, plan[i].learning);
    ++out.trials_compared;
    if (got.digest() != want.digest()) {
      msg << "first divergence in trial " << i << ": digest " << Sha256::hex(got.digest())
          << ", recorded " << Sha256::hex(want.digest());
      const int n = std::min(got.checkpoint_hash_size(), want.checkpoint_hash_size());
      int k = 0;
      while (k < n && got.checkpoint_hash(k) == want.checkpoint_hash(k)) ++k;
      const std::uint64_t every = sc.scenario.engine().checkpoint_every_events();
      msg << "; event streams agree up to event " << k * every << " and differ by event "
          << (k < n ? (k + 1) * every : std::max(got.event_count(), want.event_count()))
          << " (replayed " << got.event_count() << " events, recorded " << want.event_count()
          << ")";
      if (got.outcome() != want.outcome()) {
        msg << "; outcome " << proto::Outcome_Name(got.outcome()) << ", recorded "
            << proto::Outcome_Name(want.outcome());
      }
      out.message = msg.str();
      return out;
    }
  }
  out.identical = true;
  msg << "identical: " << out.trials_compared << " trials replayed bit for bit";
  if (lr.bytes_lost) msg << " (" << lr.report() << ")";
  out.message = msg.str();
  return out;
}

}  // namespace ttsim
