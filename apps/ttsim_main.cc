// The ttsim command line: run, replay, validate (DESIGN.md "Interfaces other parts rely on").
//
// Exit codes: 0 success, 1 run failed (or replay diverged), 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "apps/builder.h"
#include "engine/files.h"
#include "hw_bridge/bridge_arm.h"
#include "apps/primitive_run.h"
#include "apps/movement_library.h"
#include "apps/report.h"
#include "engine/plugin_registry.h"
#include "engine/progress.h"
#include "engine/study.h"
#include "engine/sweep.h"
#include "plugins/primitives/serialization.h"
#include "plugins/builtin/builtin.h"

namespace {

using namespace ttsim;

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

std::vector<std::uint64_t> parseSeeds(const std::string& s) {
  try {
    return parseSeedList(s);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--seeds", e.what());
  }
}

void printSummary(const proto::Summary& s, const std::string& out_dir) {
  std::printf("scenario %s  seed %llu  trials %u\n", s.scenario().c_str(),
              static_cast<unsigned long long>(s.seed()), s.trials());
  std::printf("success rate %.3f  mean landing error %.3f m  sim %.1f s  wall %.2f s  %.0f events/s\n",
              s.success_rate(), s.mean_landing_error_m(), s.sim_time_s(), s.wall_time_s(),
              s.events_per_second());
  if (!out_dir.empty()) std::printf("outputs in %s\n", out_dir.c_str());
  std::printf("digest %s\n", s.digest().c_str());
}

int cmdValidate(const std::string& path) {
  const auto sc = loadScenarioFile(path, app::validationEnv());
  std::printf("%s: ok (scenario sha256 %s)\n", path.c_str(), sc.sha256.c_str());
  return kExitOk;
}

struct RunArgs {
  std::vector<std::string> scenarios;
  std::optional<std::uint64_t> seed;
  std::string seeds;
  std::uint32_t trials = 0;
  std::string out = "out";
  unsigned threads = 1;
  std::string resume;
  bool quiet = false;
  bool report = false;
};

std::string stemOf(const std::string& path) {
  std::string b = path.substr(path.find_last_of('/') + 1);
  const auto dot = b.rfind('.');
  return dot == std::string::npos ? b : b.substr(0, dot);
}

int cmdRunStudy(const RunArgs& a);

// `run --report`: report.html in each output folder once the runs have finished.
int cmdRun(const RunArgs& a) {
  const int rc = cmdRunStudy(a);
  if (rc != kExitOk || !a.report) return rc;
  std::vector<std::string> dirs;
  if (!a.resume.empty()) {
    dirs.push_back(a.resume);
  } else if (a.scenarios.size() > 1) {
    for (std::size_t i = 0; i < a.scenarios.size(); ++i) {
      std::string label = stemOf(a.scenarios[i]);
      for (std::size_t j = 0; j < i; ++j) {
        if (stemOf(a.scenarios[j]) == stemOf(a.scenarios[i])) {
          label += "-" + std::to_string(i + 1);
          break;
        }
      }
      dirs.push_back(a.out + "/" + label);
    }
  } else {
    dirs.push_back(a.out);
  }
  for (const auto& d : dirs) std::printf("report %s\n", app::writeReport(d).c_str());
  return kExitOk;
}

// A hardware session's cycle statistics (wall clock; never in a digest): printed, and
// written to OUT/hil_stats.json.
void printHil(const hwb::HilSessionStats& hil, const std::string& out_dir) {
  if (hil.samples == 0 && hil.sessions == 0) return;
  std::fputs(hil.str().c_str(), stdout);
  if (!out_dir.empty()) writeFileAtomic(out_dir + "/hil_stats.json", hil.json());
}

int cmdRunStudy(const RunArgs& a) {
  const bool tty = !a.quiet && ::isatty(STDOUT_FILENO);
  auto hil = std::make_shared<hwb::HilSessionStats>();
  const auto build = app::simulationBuilder(hil);
  if (!a.resume.empty()) {
    ProgressBar bar(stdout, tty, "resume");
    StudyOptions opt;
    opt.progress = [&](std::uint32_t d, std::uint32_t n) { bar.update(d, n); };
    const auto r = resumeStudy(a.resume, build, app::validationEnv(), opt);
    bar.finish();
    printSummary(r.summary, a.resume);
    return kExitOk;
  }
  // Every scenario is loaded and validated before anything runs.
  std::vector<LoadedScenario> scs;
  if (a.scenarios.empty()) {
    scs.push_back(loadDefaultScenario(app::validationEnv()));
  } else {
    for (const auto& p : a.scenarios) scs.push_back(loadScenarioFile(p, app::validationEnv()));
  }

  if (scs.size() == 1 && a.seeds.empty()) {
    ProgressBar bar(stdout, tty, "run");
    StudyOptions opt;
    opt.seed = a.seed ? *a.seed : scs[0].scenario.seed();
    opt.max_trials = a.trials;
    opt.out_dir = a.out;
    opt.progress = [&](std::uint32_t d, std::uint32_t n) { bar.update(d, n); };
    if (scs[0].scenario.has_primitive_study()) {
      const auto r = app::runPrimitiveScenario(scs[0], opt.seed, a.out);
      printSummary(r.summary, a.out);
      return kExitOk;
    }
    const auto r = runStudy(scs[0], build, opt);
    bar.finish();
    printSummary(r.summary, a.out);
    printHil(*hil, a.out);
    return kExitOk;
  }

  // Several seeds and/or scenarios: independent runs, each single-threaded, side by side on
  // N threads. Each writes into OUT[/<scenario>]/seed-<N>/; results do not depend on N.
  struct Job {
    const LoadedScenario* sc;
    std::string label;
    std::uint64_t seed;
    std::string dir;
  };
  std::vector<Job> jobs;
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < scs.size(); ++i) {
    std::string label = a.scenarios.empty() ? "default" : stemOf(a.scenarios[i]);
    // Two files with the same name must not share an output folder.
    for (std::size_t j = 0; j < i; ++j) {
      if (stemOf(a.scenarios[j]) == stemOf(a.scenarios[i])) {
        label += "-" + std::to_string(i + 1);
        break;
      }
    }
    std::vector<std::uint64_t> seeds;
    if (!a.seeds.empty()) {
      seeds = parseSeeds(a.seeds);
    } else {
      seeds.push_back(a.seed ? *a.seed : scs[i].scenario.seed());
    }
    for (auto seed : seeds) {
      const std::string base = scs.size() > 1 ? a.out + "/" + label : a.out;
      jobs.push_back({&scs[i], label, seed, base + "/seed-" + std::to_string(seed)});
      total += planTrials(scs[i].scenario, a.trials).size();
    }
  }
  ProgressBar bar(stdout, tty, "run");
  std::atomic<std::uint64_t> done{0};
  std::atomic<std::size_t> next{0};
  std::vector<StudyResult> results(jobs.size());
  std::vector<std::string> errors(jobs.size());
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next++;
      if (i >= jobs.size()) return;
      StudyOptions opt;
      opt.seed = jobs[i].seed;
      opt.max_trials = a.trials;
      opt.out_dir = jobs[i].dir;
      opt.progress = [&](std::uint32_t, std::uint32_t) { bar.update(++done, total); };
      try {
        results[i] = jobs[i].sc->scenario.has_primitive_study()
                         ? app::runPrimitiveScenario(*jobs[i].sc, opt.seed, opt.out_dir)
                         : runStudy(*jobs[i].sc, build, opt);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  const unsigned n =
      std::max(1u, std::min<unsigned>(a.threads, static_cast<unsigned>(jobs.size())));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < n; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  bar.finish();

  int rc = kExitOk;
  std::ofstream runs(a.out + "/runs.csv");
  runs << "scenario,seed,trials,success_rate,mean_landing_error_m,digest\n";
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (!errors[i].empty()) {
      std::fprintf(stderr, "%s seed %llu: %s\n", jobs[i].label.c_str(),
                   static_cast<unsigned long long>(jobs[i].seed), errors[i].c_str());
      rc = kExitFailed;
      continue;
    }
    const auto& s = results[i].summary;
    std::printf("%s seed %llu  trials %u  success %.3f  landing error %.3f m  digest %s\n",
                jobs[i].label.c_str(), static_cast<unsigned long long>(jobs[i].seed), s.trials(),
                s.success_rate(), s.mean_landing_error_m(), s.digest().c_str());
    runs << jobs[i].label << "," << jobs[i].seed << "," << s.trials() << "," << s.success_rate()
         << "," << s.mean_landing_error_m() << "," << s.digest() << "\n";
  }
  std::printf("outputs in %s (runs.csv lists every run)\n", a.out.c_str());
  return rc;
}

struct SweepArgs {
  std::string file;
  bool local = false;
  std::string slurm_dir;
  bool submit = false;
  bool wait = false;
  std::string out;
  unsigned threads = 1;
  std::optional<std::uint32_t> task;
  std::string task_list;
  bool quiet = false;
};

std::string selfPath(const char* argv0) {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) return std::string(buf, static_cast<std::size_t>(n));
  return argv0;
}

int cmdSweep(const SweepArgs& a, const char* argv0) {
  const auto sw = loadSweepFile(a.file, app::validationEnv());
  const auto build = app::simulationBuilder();
  if (a.task) {
    // One Slurm array task: its runs, one after another.
    const auto ids = taskRunIds(a.task_list, *a.task);
    const auto p = runSweepRuns(sw, ids, a.out, 1, build, app::validationEnv(), {},
                                /*write_plan=*/false);
    std::printf("task %u: %u ran, %u already done, %u failed\n", *a.task, p.ran, p.skipped, p.failed);
    return p.failed ? kExitFailed : kExitOk;
  }
  if (!a.slurm_dir.empty()) {
    const std::string script = writeSlurmScript(sw, a.slurm_dir, selfPath(argv0));
    if (script.empty()) {
      std::printf("%s: every run is done; nothing to submit\n", a.slurm_dir.c_str());
      return kExitOk;
    }
    std::printf("wrote %s (%zu pending runs of %d)\n", script.c_str(),
                pendingRunIds(sw, a.slurm_dir).size(), sw.plan.run_size());
    if (!a.submit) return kExitOk;
    const std::string cmd = std::string("sbatch --parsable") + (a.wait ? " --wait " : " ") + "\"" + script + "\"";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      std::fprintf(stderr, "sbatch failed (%d)\n", rc);
      return kExitFailed;
    }
    return kExitOk;
  }
  const bool tty = !a.quiet && ::isatty(STDOUT_FILENO);
  ProgressBar bar(stdout, tty, "sweep");
  const auto p = runSweepRuns(sw, allRunIds(sw), a.out, a.threads, build, app::validationEnv(),
                              [&](std::uint32_t d, std::uint32_t n) { bar.update(d, n); });
  bar.finish();
  std::printf("%s: %d runs in %d settings: %u ran, %u already done, %u failed; outputs in %s/runs/\n",
              a.file.c_str(), sw.plan.run_size(), sw.plan.setting_size(), p.ran, p.skipped, p.failed,
              a.out.c_str());
  return p.failed ? kExitFailed : kExitOk;
}

int cmdMerge(const std::string& dir) {
  const auto t = mergeSweep(dir, app::validationEnv());
  for (const auto& s : t.setting()) {
    std::string assign;
    for (const auto& x : s.assignment()) assign += (assign.empty() ? "" : " ") + x;
    for (const auto& m : s.metric()) {
      if (m.name() != "success_rate" && m.name() != "mean_landing_error_m") continue;
      std::printf("%s  %-40s %-22s %.4f  [%.4f, %.4f]  (%u runs)\n", s.id().c_str(),
                  assign.c_str(), m.name().c_str(), m.mean(), m.ci95_low(), m.ci95_high(), s.runs());
    }
  }
  std::printf("wrote %s/merged.csv and %s/merged.json\n", dir.c_str(), dir.c_str());
  return kExitOk;
}

struct LibraryArgs {
  std::string run_dir;
  std::string out;
  int max = 0;
  bool successful_only = false;
  bool text = false;
};

// `ttsim library RUN_DIR --out LIB.pb`: the run's recorded strokes → a movement library.
int cmdLibrary(const LibraryArgs& a) {
  app::LibraryOptions o;
  o.max_strokes = a.max;
  o.successful_only = a.successful_only;
  const app::LibraryBuild b = app::buildMovementLibraryFromRun(a.run_dir, o);
  primitives::writeLibrary(b.library, a.out);
  std::string text_path;
  if (a.text) {
    const auto dot = a.out.find_last_of('.');
    const auto slash = a.out.find_last_of('/');
    text_path = (dot == std::string::npos || (slash != std::string::npos && dot < slash)
                     ? a.out
                     : a.out.substr(0, dot)) + ".pbtxt";
    if (text_path != a.out) primitives::writeLibrary(b.library, text_path);
  }
  for (const auto& s : b.skipped) std::fprintf(stderr, "library: skipped %s\n", s.c_str());
  std::printf("library %s: %d strokes of %d demonstrations (%s, %zu unsegmentable skipped), %d "
              "primitives; imitation residual RMS mean %.3g rad, max %.3g rad%s%s\n",
              a.out.c_str(), b.strokes_used, b.demonstrations,
              a.successful_only ? "successful only" : "all", b.skipped.size(), b.library.primitive_size(),
              b.mean_rmse_rad, b.max_rmse_rad, text_path.empty() ? "" : "; text ",
              text_path.c_str());
  return kExitOk;
}

int cmdReport(const std::string& dir) {
  std::printf("wrote %s\n", app::writeReport(dir).c_str());
  return kExitOk;
}

int cmdReplay(const std::string& log) {
  const auto r = replayLog(log, app::simulationBuilder(), app::validationEnv());
  std::printf("%s: %s\n", log.c_str(), r.message.c_str());
  return r.identical ? kExitOk : kExitFailed;
}

std::string versionText() {
  std::ostringstream os;
  os << "ttsim " << ttsimVersion() << "\n";
  for (const auto& [k, v] : libraryVersions()) {
    if (k != "ttsim") os << "  " << k << " " << v << "\n";
  }
  os << "  build flags: " << buildFlags() << "\n";
  os << "  scenario schema " << kSchemaVersion << ", log format " << 1 << ", plugin ABI "
     << 1 << "\n";
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ttsim — deterministic co-simulation of robot table tennis "
               "(Mülling et al., IJRR 2013)"};
  app.require_subcommand(0, 1);
  bool version = false;
  app.add_flag("--version", version, "print the version, library versions and build flags");

  RunArgs ra;
  auto* run = app.add_subcommand("run", "run a study (no SCENARIO: the embedded default)");
  run->add_option("scenario", ra.scenarios,
                  "scenario file(s) (.pbtxt); several run side by side, each in OUT/<name>/");
  run->add_option("--seed", ra.seed, "seed (default: the scenario's)");
  run->add_option("--seeds", ra.seeds, "several seeds, e.g. 1-8 or 1,3,5: one run each in OUT/seed-N");
  run->add_option("--trials", ra.trials, "run only the first N trials of the study");
  run->add_option("--out", ra.out, "output folder (summary.json, trials.csv, log.ttlog)")
      ->capture_default_str();
  run->add_option("--threads", ra.threads, "parallel runs over --seeds (results identical)")
      ->check(CLI::Range(1u, 256u));
  run->add_option("--resume", ra.resume, "continue the killed study in this folder");
  run->add_flag("--quiet", ra.quiet, "no progress bar");
  run->add_flag("--report", ra.report, "write OUT/report.html after the run (as `ttsim report OUT`)");

  std::string replay_log;
  auto* replay = app.add_subcommand("replay", "re-run a log and check it bit for bit (exit 0 identical, 1 diverged)");
  replay->add_option("log", replay_log, "log.ttlog")->required();

  std::string validate_path;
  auto* validate = app.add_subcommand("validate", "check a scenario file (exit 2 on errors)");
  validate->add_option("scenario", validate_path, "scenario file")->required();

  SweepArgs sa;
  auto* sweep = app.add_subcommand("sweep", "expand a sweep file and run it locally or on Slurm");
  sweep->add_option("sweep", sa.file, "sweep file (.pbtxt)")->required();
  auto* local = sweep->add_flag("--local", sa.local, "run every pending run on this machine");
  sweep->add_option("--out", sa.out, "sweep folder for --local and --task")->default_val("sweep-out");
  sweep->add_option("--threads", sa.threads, "parallel runs for --local")->check(CLI::Range(1u, 256u));
  auto* slurm = sweep->add_option("--slurm", sa.slurm_dir, "write a Slurm job-array script for the pending runs into DIR");
  sweep->add_flag("--submit", sa.submit, "with --slurm: submit the script with sbatch");
  sweep->add_flag("--wait", sa.wait, "with --submit: wait for the job to finish (sbatch --wait)");
  auto* task = sweep->add_option("--task", sa.task, "run one array task (used by the generated script)");
  sweep->add_option("--task-list", sa.task_list, "the task list of --task");
  sweep->add_flag("--quiet", sa.quiet, "no progress bar");
  local->excludes(slurm);
  task->excludes(local)->excludes(slurm);

  std::string merge_dir;
  auto* merge = app.add_subcommand("merge", "aggregate a sweep folder into merged.csv / merged.json");
  merge->add_option("dir", merge_dir, "sweep folder")->required();

  std::string report_dir;
  auto* report = app.add_subcommand(
      "report", "write RUN_DIR/report.html: a self-contained HTML study report (exit 2 on a bad RUN_DIR)");
  report->add_option("run_dir", report_dir, "a run, seeds (seed-N/) or primitive-study folder")->required();

  LibraryArgs la;
  auto* library = app.add_subcommand(
      "library", "build a movement library (DmpLibrary) from a run's recorded demonstrations (exit 2 on bad input)");
  library->add_option("run_dir", la.run_dir, "a run folder whose player recorded demonstrations")->required();
  library->add_option("--out", la.out, "library file: .pb (binary) or .pbtxt (text)")->required();
  library->add_option("--max", la.max, "use at most N strokes, in trial order")->check(CLI::Range(1, 1000000));
  library->add_flag("--successful-only", la.successful_only, "only strokes that returned the ball onto the court");
  library->add_flag("--text", la.text, "also write the library in text format (LIB.pbtxt)");

  std::string plugins_footer = "Built-in plugins:";
  for (const auto& [k, v] : plugins::builtinRegistry().list()) plugins_footer += "\n  " + k + "  " + v;
  plugins_footer += "\nExit codes: 0 success, 1 run failed, 2 bad input.";
  app.footer(plugins_footer);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  if (version) {
    std::fputs(versionText().c_str(), stdout);
    return kExitOk;
  }
  try {
    if (*run) return cmdRun(ra);
    if (*replay) return cmdReplay(replay_log);
    if (*validate) return cmdValidate(validate_path);
    if (*sweep) {
      if (!sa.local && sa.slurm_dir.empty() && !sa.task) {
        std::fprintf(stderr, "sweep: expected --local, --slurm DIR or --task N\n");
        return kExitBadInput;
      }
      if (sa.task && sa.task_list.empty()) {
        std::fprintf(stderr, "sweep: --task needs --task-list\n");
        return kExitBadInput;
      }
      return cmdSweep(sa, argv[0]);
    }
    if (*merge) return cmdMerge(merge_dir);
    if (*report) return cmdReport(report_dir);
    if (*library) return cmdLibrary(la);
    std::fputs(app.help().c_str(), stdout);
    return kExitOk;
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const app::ReportInputError& e) {
    std::fprintf(stderr, "report: %s\n", e.what());
    return kExitBadInput;
  } catch (const app::LibraryInputError& e) {
    std::fprintf(stderr, "library: %s\n", e.what());
    return kExitBadInput;
  } catch (const CLI::ValidationError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  } catch (const ZenoError& e) {
    std::fprintf(stderr, "run failed: %s\n", e.what());
    return kExitFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "run failed: %s\n", e.what());
    return kExitFailed;
  }
}
