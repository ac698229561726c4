#include "apps/movement_library.h"

#include <google/protobuf/text_format.h>
#include <sys/stat.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/recorder.h"
#include "plugins/primitives/serialization.h"
#include "plugins/primitives/stroke_library.h"
#include "scenario.pb.h"

namespace ttsim::app {

namespace {

constexpr int kDofs = 7;

bool isDir(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool isFile(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

primitives::Demonstration demonstrationOf(const proto::StrokeDemonstration& d,
                                          const std::string& where) {
  if (!(d.sample_period_s() > 0.0)) {
    throw LibraryInputError(where + ": demonstration.sample_period_s = " +
                            std::to_string(d.sample_period_s()) + ": expected > 0");
  }
  if (d.q_rad_size() % kDofs != 0 || d.q_rad_size() < 4 * kDofs) {
    throw LibraryInputError(where + ": demonstration.q_rad has " + std::to_string(d.q_rad_size()) +
                            " values: expected 7 per sample and at least 4 samples");
  }
  const int k_samples = d.q_rad_size() / kDofs;
  primitives::Demonstration demo;
  demo.sample_period_s = d.sample_period_s();
  demo.position.resize(kDofs, k_samples);
  for (int k = 0; k < k_samples; ++k) {
    for (int i = 0; i < kDofs; ++i) demo.position(i, k) = d.q_rad(k * kDofs + i);
  }
  for (int i = 0; i < kDofs; ++i) demo.dof_names.push_back("wam_j" + std::to_string(i + 1));
  return demo;
}

int contactSample(const proto::StrokeDemonstration& d, const std::string& where) {
  if (!d.contact() || !d.has_contact_t_s()) {
    throw LibraryInputError(where +
                            ": demonstration.contact = false: the racket never met the ball, "
                            "so the stroke has no hit to segment at (expected a stroke with "
                            "contact; --successful-only takes only returned balls)");
  }
  const int k_samples = d.q_rad_size() / kDofs;
  const double k = std::round((d.contact_t_s() - d.t0_s()) / d.sample_period_s());
  if (!(k > 0.0 && k < k_samples - 1)) {
    std::ostringstream m;
    m << where << ": demonstration.contact_t_s = " << d.contact_t_s() << ": expected inside the "
      << "recording (t0_s = " << d.t0_s() << ", " << k_samples << " samples of "
      << d.sample_period_s() << " s)";
    throw LibraryInputError(m.str());
  }
  return static_cast<int>(k);
}

std::vector<double> racketQuaternionFromNormal(const std::vector<double>& n) {
  if (n.size() != 3) throw LibraryInputError("racket_normal: expected 3 values");
  Eigen::Vector3d nv(n[0], n[1], n[2]);
  if (!(nv.norm() > 0.0)) throw LibraryInputError("racket_normal: expected a non-zero vector");
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), nv);
  Eigen::Quaterniond u = q.normalized();
  if (u.w() < 0.0) u.coeffs() = -u.coeffs();  // one sign for the same rotation
  return {u.w(), u.x(), u.y(), u.z()};
}

LibraryBuild buildMovementLibrary(const std::vector<proto::TrialRecord>& trials,
                                  const std::string& source, const std::string& library_name,
                                  const LibraryOptions& options) {
  LibraryBuild out;
  out.library.set_name(library_name);
  std::vector<const proto::TrialRecord*> chosen;
  for (const auto& t : trials) {
    if (!t.has_demonstration()) continue;
    ++out.demonstrations;
    if (options.successful_only && t.outcome() != proto::RETURNED_ON) continue;
    chosen.push_back(&t);
  }
  if (out.demonstrations == 0) {
    throw LibraryInputError(
        "no trial record carries a demonstration (expected a run of the "
        "analytic player with record_demonstration: true)");
  }
  if (chosen.empty()) {
    throw LibraryInputError(std::to_string(out.demonstrations) +
                            " demonstrations, none of a successful stroke (outcome RETURNED_ON)");
  }
  double rmse_sum = 0.0;
  int rmse_count = 0;
  for (const proto::TrialRecord* t : chosen) {
    if (options.max_strokes > 0 && out.strokes_used >= options.max_strokes) break;
    const std::string where = "trial " + std::to_string(t->index());
    const proto::StrokeDemonstration& d = t->demonstration();
    primitives::Demonstration demo = demonstrationOf(d, where);
    demo.source = source + " trial=" + std::to_string(t->index());
    const int contact = contactSample(d, where);
    primitives::StrokePrimitives sp;
    try {
      sp = primitives::imitateStroke(demo, contact, options.imitation);
    } catch (const std::invalid_argument& e) {
      // A recorded stroke without one of the paper's boundaries (e.g. no backswing before the
      // hit): not a template; skipped and reported, the next stroke takes its place.
      out.skipped.push_back(where + ": cannot segment or imitate the stroke: " + e.what());
      continue;
    }
    const primitives::Demonstration full =
        primitives::sliceDemonstration(demo, 0, static_cast<int>(demo.position.cols()) - 1);
    const std::vector<double> normal(d.racket_normal().begin(), d.racket_normal().end());
    const std::vector<double> quat = racketQuaternionFromNormal(normal);
    for (int i = 0; i < 4; ++i) {
      primitives::PrimitiveParameters& p = sp.primitive[static_cast<size_t>(i)];
      const auto r = sp.segments.segment[static_cast<size_t>(i)];
      const Eigen::VectorXd rmse =
          primitives::reproductionRmse(p, primitives::sliceDemonstration(full, r.first, r.last));
      out.max_rmse_rad = std::max(out.max_rmse_rad, rmse.maxCoeff());
      rmse_sum += rmse.maxCoeff();
      ++rmse_count;
      p.name = "trial" + std::to_string(t->index()) + "-" + p.name;
      // The hitting point is the ball's planned position at the hit (ball_at_hit = [p, v]).
      auto& a = p.augmented_state;
      a.clear_hit_position_m();
      a.clear_racket_velocity_mps();
      a.clear_racket_orientation_wxyz();
      for (int k = 0; k < 3 && k < d.ball_at_hit_size(); ++k)
        a.add_hit_position_m(d.ball_at_hit(k));
      for (double v : d.racket_velocity_mps()) a.add_racket_velocity_mps(v);
      for (double v : quat) a.add_racket_orientation_wxyz(v);
      out.library.add_primitive()->CopyFrom(primitives::toProto(p));
    }
    out.trial.push_back(t->index());
    ++out.strokes_used;
  }
  if (out.strokes_used == 0) {
    throw LibraryInputError("none of the " + std::to_string(chosen.size()) +
                            " chosen strokes could be segmented (first: " + out.skipped.front() +
                            ")");
  }
  out.mean_rmse_rad = rmse_sum / rmse_count;
  return out;
}

LibraryBuild buildMovementLibraryFromRun(const std::string& run_dir,
                                         const LibraryOptions& options) {
  if (!isDir(run_dir)) throw LibraryInputError(run_dir + ": no such run directory");
  const std::string log = run_dir + "/log.ttlog";
  if (!isFile(log))
    throw LibraryInputError(log + ": cannot read (missing; expected a `ttsim run` output folder)");
  LogReadResult lr;
  try {
    lr = readLog(log);
  } catch (const std::exception& e) {
    throw LibraryInputError(log + ": " + e.what());
  }
  if (lr.bad_magic) throw LibraryInputError(log + ": not a ttsim log (bad magic)");
  std::vector<proto::TrialRecord> trials;
  const proto::Manifest* manifest = nullptr;
  for (const auto& rec : lr.records) {
    if (rec.has_manifest() && manifest == nullptr) manifest = &rec.manifest();
    if (rec.has_trial()) trials.push_back(rec.trial());
  }
  if (manifest == nullptr) throw LibraryInputError(log + ": has no manifest record");
  proto::Scenario sc;
  google::protobuf::TextFormat::Parser parser;
  parser.AllowUnknownField(true);
  std::string name = "scenario";
  if (parser.ParseFromString(manifest->scenario_text(), &sc) && sc.has_name()) name = sc.name();
  const std::string source = name + " seed=" + std::to_string(manifest->seed());
  try {
    return buildMovementLibrary(trials, source, name + " seed=" + std::to_string(manifest->seed()),
                                options);
  } catch (const LibraryInputError& e) {
    throw LibraryInputError(log + ": " + e.what());
  }
}

}  // namespace ttsim::app
