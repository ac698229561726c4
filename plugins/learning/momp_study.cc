#include "plugins/learning/momp_study.h"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "plugins/learning/momp.h"
#include "plugins/primitives/stroke_library.h"
#include "plugins/primitives/stroke_synthesis.h"

namespace ttsim::learning {

namespace tp = ttsim::primitives;

namespace {

const std::vector<proto::AugmentedField> kFields{proto::AUGMENTED_FIELD_JOINT_POSITION,
                                                 proto::AUGMENTED_FIELD_JOINT_VELOCITY,
                                                 proto::AUGMENTED_FIELD_TIME_TO_HIT};

struct Situation {
  Eigen::VectorXd y0, yd0, ydd0, goal, goal_velocity, x;
  double duration_s = 0.0;
};

tp::ImitationOptions imitationOptions(const proto::PrimitiveStudy& study) {
  const proto::DmpOptions& o = study.primitive();
  tp::ImitationOptions io;
  io.formulation = tp::Formulation::kMuelling2013;
  io.basis_count = static_cast<int>(o.basis_count());
  io.overlap = o.overlap();
  io.alpha_y = o.alpha_y();
  io.beta_y = o.beta_y();
  io.phase_end = o.phase_end();
  io.substeps = static_cast<int>(o.substeps());
  return io;
}

tp::PrimitiveParameters hitPrimitive(const proto::PrimitiveStudy& study, std::uint64_t seed,
                                     int index) {
  tp::StrokeOptions so;
  so.sample_period_s = study.demonstration().sample_period_s();
  so.jitter = study.demonstration().jitter();
  so.noise_std_rad = study.demonstration().noise_std_rad();
  const tp::SyntheticStroke s = tp::synthesizeStroke(seed, index, so);
  tp::PrimitiveParameters p =
      tp::imitateStroke(s.recording, s.contact_index, imitationOptions(study))
          .primitive[static_cast<int>(tp::Submovement::kHit)];
  p.name = "stroke seed=" + std::to_string(seed) + " index=" + std::to_string(index);
  return p;
}

// The movement's end: integrate with the control period up to T (the last step shortened).
template <class Stepper>
void runTo(double duration_s, double dt, Stepper&& step) {
  const auto n = static_cast<long>(std::floor(duration_s / dt + 1e-9));
  for (long k = 0; k < n; ++k) step(dt);
  const double rest = duration_s - static_cast<double>(n) * dt;
  if (rest > 1e-12) step(rest);
}

struct Score {
  double error = 0.0;   // mean |q̇(T) − q̇_hit| over the error joints [rad/s]
  double reward = 0.0;  // exp(−‖q̇(T) − q̇_hit‖₂)
};

Score score(const Eigen::VectorXd& velocity, const Situation& s, int error_dofs) {
  const int n = static_cast<int>(velocity.size());
  const Eigen::VectorXd d = (velocity - s.goal_velocity).tail(error_dofs);
  (void)n;
  return {d.cwiseAbs().mean(), std::exp(-d.norm())};
}

Score runSingle(const tp::PrimitiveParameters& p, const Situation& s, double dt, int error_dofs) {
  tp::Primitive prim(p);
  prim.start(s.y0, s.yd0, s.ydd0, s.goal, s.goal_velocity, s.duration_s);
  runTo(s.duration_s, dt, [&](double h) { prim.step(h); });
  return score(prim.velocity(), s, error_dofs);
}

Score runMomp(MompPolicy& momp, const Situation& s, double dt, int error_dofs) {
  momp.startMovement(s.x, s.y0, s.yd0, s.ydd0, s.goal, s.goal_velocity, s.duration_s);
  runTo(s.duration_s, dt, [&](double h) { momp.step(h); });
  return score(momp.movement().velocity(), s, error_dofs);
}

MompConfig mompConfig(const proto::MompStudyOptions& o, int dofs, MompMode mode) {
  MompConfig c;
  c.mode = mode;
  c.fields = kFields;
  c.gating.length_scale.resize(2 * dofs + 1);
  c.gating.length_scale.head(dofs).setConstant(o.length_scale_rad());
  c.gating.length_scale.segment(dofs, dofs).setConstant(o.length_scale_rad_s());
  c.gating.length_scale(2 * dofs) = o.length_scale_s();
  c.gating.reward_scale = o.reward_scale();
  c.gating.locality_gain = o.locality_gain();
  c.gating.prior_precision = o.prior_precision();
  c.gating.noise_precision = o.noise_precision();
  return c;
}

struct MixRun {
  double untrained = 0.0, best = 0.0, mix = 0.0, effective = 0.0;
  std::vector<double> train_error;
};

MixRun momStudy(const std::vector<tp::PrimitiveParameters>& library,
                const std::vector<Situation>& train, const std::vector<Situation>& eval,
                const proto::MompStudyOptions& o, double dt, int error_dofs) {
  const int dofs = library.front().dofs();
  MixRun r;
  MompPolicy untrained(library, mompConfig(o, dofs, MompMode::kUntrained));
  for (const Situation& s : eval)
    r.untrained += runMomp(untrained, s, dt, error_dofs).error / eval.size();
  MompPolicy policy(library, mompConfig(o, dofs, MompMode::kMix));
  for (const Situation& s : train) {
    const Score sc = runMomp(policy, s, dt, error_dofs);
    policy.learn(sc.reward);
    r.train_error.push_back(sc.error);
  }
  // Evaluation: no learning, so the order of the two modes does not matter.
  for (const Situation& s : eval) {
    r.mix += runMomp(policy, s, dt, error_dofs).error / eval.size();
    r.effective += policy.effectiveMixed() / eval.size();
  }
  policy.setMode(MompMode::kBest);
  for (const Situation& s : eval) r.best += runMomp(policy, s, dt, error_dofs).error / eval.size();
  return r;
}

void writeText(const std::string& path, const std::string& text) {
  std::ofstream os(path);
  os << text;
  if (!os) throw std::runtime_error(path + ": cannot write");
}

}  // namespace

proto::PrimitiveStudyResult runMompVelocityStudy(const proto::PrimitiveStudy& study,
                                                 const std::string& out_dir) {
  if (study.kind() != proto::PRIMITIVE_STUDY_FIG8_MOMP) {
    throw std::invalid_argument("PrimitiveStudy.kind: expected FIG8_MOMP");
  }
  const proto::MompStudyOptions& o = study.momp();
  const int L = static_cast<int>(study.demonstration().count());
  if (L < 1) throw std::invalid_argument("demonstration.count = 0: expected >= 1 demonstrations");
  if (o.train_trials() < 1 || o.eval_trials() < 1) {
    throw std::invalid_argument("momp.train_trials and momp.eval_trials: expected >= 1");
  }
  if (o.error_dofs() < 1 || o.error_dofs() > 7) {
    throw std::invalid_argument("momp.error_dofs = " + std::to_string(o.error_dofs()) +
                                ": expected 1 ... 7");
  }
  std::vector<unsigned> sizes(o.library_size().begin(), o.library_size().end());
  if (sizes.empty()) sizes = {1, 5, 10, 15, 20, 25};
  for (unsigned n : sizes) {
    if (n < 1 || static_cast<int>(n) > L) {
      throw std::invalid_argument("momp.library_size = " + std::to_string(n) +
                                  ": expected 1 ... demonstration.count = " + std::to_string(L));
    }
  }
  const double dt = study.primitive().control_period_s() > 0.0
                        ? study.primitive().control_period_s()
                        : study.demonstration().sample_period_s();
  const int error_dofs = static_cast<int>(o.error_dofs());
  std::filesystem::create_directories(out_dir);

  std::vector<tp::PrimitiveParameters> library;
  for (int i = 0; i < L; ++i) library.push_back(hitPrimitive(study, study.seed(), i));
  const int n_situations = static_cast<int>(o.train_trials() + o.eval_trials());
  std::vector<Situation> train, eval;
  for (int k = 0; k < n_situations; ++k) {
    // Situations come from their own seed, so every library seed meets the same balls.
    const tp::PrimitiveParameters p = hitPrimitive(study, o.situation_seed(), k);
    Situation s{p.start_position,     p.start_velocity,
                p.start_acceleration, p.goal_position,
                p.goal_velocity,      augmentedVector(p.augmented_state, kFields, p.dofs(), p.name),
                p.duration_s};
    (k < static_cast<int>(o.train_trials()) ? train : eval).push_back(s);
  }

  proto::PrimitiveStudyResult result;
  result.set_name(study.name());
  result.set_kind(study.kind());
  result.set_seed(study.seed());
  result.set_dofs(7);
  proto::MompStudyResult* m = result.mutable_momp();
  m->set_library_size(static_cast<unsigned>(L));
  double lo = 1e300, hi = 0.0;
  for (const auto& p : library) {
    double e = 0.0;
    for (const Situation& s : eval) e += runSingle(p, s, dt, error_dofs).error / eval.size();
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  m->set_single_error_min_rad_s(lo);
  m->set_single_error_max_rad_s(hi);
  const MixRun full = momStudy(library, train, eval, o, dt, error_dofs);
  m->set_untrained_error_rad_s(full.untrained);
  m->set_best_error_rad_s(full.best);
  m->set_mix_error_rad_s(full.mix);
  m->set_mix_effective_primitives(full.effective);
  for (double e : full.train_error) m->add_train_error_rad_s(e);
  std::string fig8b = "library_size,untrained_error_rad_s,mix_error_rad_s\n";
  for (unsigned n : sizes) {
    const std::vector<tp::PrimitiveParameters> sub(library.begin(), library.begin() + n);
    const MixRun r = momStudy(sub, train, eval, o, dt, error_dofs);
    m->add_sweep_library_size(n);
    m->add_sweep_untrained_error_rad_s(r.untrained);
    m->add_sweep_mix_error_rad_s(r.mix);
    fig8b +=
        std::to_string(n) + "," + std::to_string(r.untrained) + "," + std::to_string(r.mix) + "\n";
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "setting,error_rad_s,paper_error_rad_s\nsingle_min,%.6f,0.02\nsingle_max,%.6f,0.4\n"
                "untrained,%.6f,0.08\nbest,%.6f,0.05\nmix,%.6f,0.02\n",
                lo, hi, full.untrained, full.best, full.mix);
  writeText(out_dir + "/fig8a.csv", buf);
  writeText(out_dir + "/fig8b.csv", fig8b);
  std::string curve = "trial,error_rad_s\n";
  for (std::size_t k = 0; k < full.train_error.size(); ++k)
    curve += std::to_string(k) + "," + std::to_string(full.train_error[k]) + "\n";
  writeText(out_dir + "/train_curve.csv", curve);
  for (const char* f : {"fig8a.csv", "fig8b.csv", "train_curve.csv", "result.json"})
    result.add_file(f);
  std::string json;
  google::protobuf::util::JsonPrintOptions opt;
  opt.add_whitespace = true;
  opt.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(result, &json, opt).ok()) {
    throw std::runtime_error(out_dir + "/result.json: JSON serialisation failed");
  }
  writeText(out_dir + "/result.json", json);
  return result;
}

}  // namespace ttsim::learning
