#include "plugins/learning/momp.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace ttsim::learning {

namespace tp = ttsim::primitives;

const char* mompModeName(MompMode mode) {
  switch (mode) {
    case MompMode::kUntrained:
      return "untrained";
    case MompMode::kBest:
      return "best";
    case MompMode::kMix:
      return "mix";
  }
  return "unknown";
}

MompMode parseMompMode(const std::string& name) {
  if (name == "untrained") return MompMode::kUntrained;
  if (name == "best") return MompMode::kBest;
  if (name == "mix") return MompMode::kMix;
  throw std::invalid_argument("momp mode = \"" + name +
                              "\": expected \"untrained\", \"best\" or \"mix\"");
}

proto::MompMode toProto(MompMode mode) {
  switch (mode) {
    case MompMode::kUntrained:
      return proto::MOMP_MODE_UNTRAINED;
    case MompMode::kBest:
      return proto::MOMP_MODE_BEST;
    case MompMode::kMix:
      return proto::MOMP_MODE_MIX;
  }
  return proto::MOMP_MODE_UNSPECIFIED;
}

MompMode fromProto(proto::MompMode mode) {
  switch (mode) {
    case proto::MOMP_MODE_UNTRAINED:
      return MompMode::kUntrained;
    case proto::MOMP_MODE_BEST:
      return MompMode::kBest;
    case proto::MOMP_MODE_MIX:
      return MompMode::kMix;
    default:
      break;
  }
  throw std::invalid_argument("momp mode: expected UNTRAINED, BEST or MIX, got " +
                              std::to_string(static_cast<int>(mode)));
}

namespace {

int fieldSize(proto::AugmentedField f, int dofs) {
  switch (f) {
    case proto::AUGMENTED_FIELD_HIT_POSITION:
      return 3;
    case proto::AUGMENTED_FIELD_RACKET_VELOCITY:
      return 3;
    case proto::AUGMENTED_FIELD_TIME_TO_HIT:
      return 1;
    case proto::AUGMENTED_FIELD_JOINT_POSITION:
      return dofs;
    case proto::AUGMENTED_FIELD_JOINT_VELOCITY:
      return dofs;
    default:
      break;
  }
  throw std::invalid_argument(
      "augmented state field " + std::to_string(static_cast<int>(f)) +
      ": expected HIT_POSITION, RACKET_VELOCITY, TIME_TO_HIT, JOINT_POSITION or JOINT_VELOCITY");
}

template <class Repeated>
void append(const Repeated& values, int expected, const std::string& who, const char* field,
            Eigen::VectorXd& out, int& at) {
  if (values.size() != expected) {
    throw std::invalid_argument(who + ": augmented_state." + field + ": expected " +
                                std::to_string(expected) + " values, got " +
                                std::to_string(values.size()));
  }
  for (int k = 0; k < expected; ++k) out(at++) = values.Get(k);
}

Eigen::MatrixXd centresOf(const std::vector<tp::PrimitiveParameters>& library,
                          const std::vector<proto::AugmentedField>& fields) {
  if (library.empty())
    throw std::invalid_argument("momp: expected a library of >= 1 primitive, got 0");
  if (fields.empty())
    throw std::invalid_argument("momp: expected >= 1 augmented-state field, got 0");
  const int dofs = library.front().dofs();
  Eigen::MatrixXd centres(static_cast<Eigen::Index>(library.size()), augmentedSize(fields, dofs));
  for (std::size_t i = 0; i < library.size(); ++i) {
    const std::string who = "primitive " + std::to_string(i) + " (\"" + library[i].name + "\")";
    centres.row(static_cast<Eigen::Index>(i)) =
        augmentedVector(library[i].augmented_state, fields, dofs, who).transpose();
  }
  return centres;
}

}  // namespace

int augmentedSize(const std::vector<proto::AugmentedField>& fields, int dofs) {
  int n = 0;
  for (proto::AugmentedField f : fields) n += fieldSize(f, dofs);
  return n;
}

Eigen::VectorXd augmentedVector(const proto::DmpAugmentedState& state,
                                const std::vector<proto::AugmentedField>& fields, int dofs,
                                const std::string& who) {
  Eigen::VectorXd x(augmentedSize(fields, dofs));
  int at = 0;
  for (proto::AugmentedField f : fields) {
    switch (f) {
      case proto::AUGMENTED_FIELD_HIT_POSITION:
        append(state.hit_position_m(), 3, who, "hit_position_m", x, at);
        break;
      case proto::AUGMENTED_FIELD_RACKET_VELOCITY:
        append(state.racket_velocity_mps(), 3, who, "racket_velocity_mps", x, at);
        break;
      case proto::AUGMENTED_FIELD_TIME_TO_HIT:
        if (!state.has_time_to_hit_s())
          throw std::invalid_argument(who + ": augmented_state.time_to_hit_s: missing");
        x(at++) = state.time_to_hit_s();
        break;
      case proto::AUGMENTED_FIELD_JOINT_POSITION:
        append(state.joint_position_rad(), dofs, who, "joint_position_rad", x, at);
        break;
      case proto::AUGMENTED_FIELD_JOINT_VELOCITY:
        append(state.joint_velocity_rad_s(), dofs, who, "joint_velocity_rad_s", x, at);
        break;
      default:
        fieldSize(f, dofs);  // throws
    }
  }
  return x;
}

MompPolicy::MompPolicy(std::vector<tp::PrimitiveParameters> library, MompConfig config)
    : library_(std::move(library)),
      config_(std::move(config)),
      gating_(config_.gating, centresOf(library_, config_.fields)) {
  prepareLibrary();
}

MompPolicy::MompPolicy(std::vector<tp::PrimitiveParameters> library, MompConfig config,
                       GatingNetwork gating, std::uint64_t movements, std::uint64_t updates)
    : MompPolicy(std::move(library), std::move(config)) {
  if (gating.size() != size() || gating.dim() != stateSize() ||
      gating.centres() != gating_.centres()) {
    throw std::invalid_argument("momp state: the gating network does not belong to this library");
  }
  gating_ = std::move(gating);
  config_.gating = gating_.config();
  movements_ = movements;
  updates_ = updates;
}

// The collapse identity needs one canonical system and one moving target: same formulation,
// constants, basis, DoFs and g̈_f. The demo duration is irrelevant to a mixed movement (T_f comes
// from δ), so mix_ holds copies with one common duration_s, which collapseMixture compares.
void MompPolicy::prepareLibrary() {
  if (!(config_.min_coefficient >= 0.0 && config_.min_coefficient < 1.0)) {
    throw std::invalid_argument(
        "momp.min_coefficient = " + std::to_string(config_.min_coefficient) +
        ": expected a value in [0, 1)");
  }
  mix_ = library_;
  std::vector<const tp::PrimitiveParameters*> ptrs;
  for (auto& p : mix_) {
    p.duration_s = mix_.front().duration_s;
    ptrs.push_back(&p);
  }
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(size(), 1.0 / size());
  const tp::PrimitiveParameters& p0 = mix_.front();
  tp::collapseMixture(ptrs, c, p0.start_position,
                      p0.goal_position);  // throws, naming the primitive
}

void MompPolicy::coefficients(const Eigen::Ref<const Eigen::VectorXd>& x,
                              Eigen::Ref<Eigen::VectorXd> c) const {
  gating_.weights(x, c);
  applyMode(c);
}

void MompPolicy::applyMode(Eigen::Ref<Eigen::VectorXd> c) const {
  if (config_.mode == MompMode::kBest) {
    Eigen::Index best = 0;
    c.maxCoeff(&best);  // first maximum: deterministic tie-break by library order
    c.setZero();
    c(best) = 1.0;
  }
}

const Eigen::VectorXd& MompPolicy::select(const Eigen::Ref<const Eigen::VectorXd>& x,
                                          RngStream* explore) {
  if (x.size() != stateSize()) {
    throw std::invalid_argument("momp x: expected " + std::to_string(stateSize()) + ", got " +
                                std::to_string(x.size()));
  }
  x_ = x;
  gamma_.resize(size());
  gating_.weights(x, gamma_);
  c_.resize(size());
  if (explore != nullptr && config_.mode != MompMode::kUntrained &&
      config_.gating.exploration != GatingExploration::kNone) {
    gating_.exploringWeights(x, *explore, c_);
  } else {
    c_ = gamma_;
  }
  applyMode(c_);
  mixed_count_ = 0;
  for (int i = 0; i < size(); ++i) mixed_count_ += c_(i) > config_.min_coefficient ? 1 : 0;
  pending_ = true;
  ++movements_;
  return c_;
}

tp::PrimitiveParameters MompPolicy::collapse(const Eigen::Ref<const Eigen::VectorXd>& c,
                                             const Eigen::Ref<const Eigen::VectorXd>& y0,
                                             const Eigen::Ref<const Eigen::VectorXd>& goal) const {
  if (c.size() != size() || !(c.minCoeff() >= 0.0)) {
    throw std::invalid_argument("momp coefficients: expected " + std::to_string(size()) +
                                " non-negative entries");
  }
  if (y0.size() != dofs() || goal.size() != dofs()) {
    throw std::invalid_argument("momp y0/goal: expected " + std::to_string(dofs()) + " entries");
  }
  // Drop negligible weights (they cost collapse time, not tick time) and renormalise.
  std::vector<const tp::PrimitiveParameters*> used;
  Eigen::VectorXd cu(size());
  for (int i = 0; i < size(); ++i) {
    if (c(i) > config_.min_coefficient) {
      cu(static_cast<Eigen::Index>(used.size())) = c(i);
      used.push_back(&mix_[static_cast<std::size_t>(i)]);
    }
  }
  if (used.empty()) {
    throw std::invalid_argument("momp coefficients: none above min_coefficient");
  }
  const auto n = static_cast<Eigen::Index>(used.size());
  const Eigen::VectorXd cn = cu.head(n) / cu.head(n).sum();
  return tp::collapseMixture(used, cn, y0, goal);
}

void MompPolicy::startMovement(const Eigen::Ref<const Eigen::VectorXd>& x,
                               const Eigen::Ref<const Eigen::VectorXd>& y0,
                               const Eigen::Ref<const Eigen::VectorXd>& yd0,
                               const Eigen::Ref<const Eigen::VectorXd>& ydd0,
                               const Eigen::Ref<const Eigen::VectorXd>& goal,
                               const Eigen::Ref<const Eigen::VectorXd>& goal_velocity,
                               double duration_s) {
  if (y0.size() != dofs() || goal.size() != dofs()) {
    throw std::invalid_argument("momp y0/goal: expected " + std::to_string(dofs()) + " entries");
  }
  select(x);
  movement_.emplace(collapse(c_, y0, goal));
  movement_->start(y0, yd0, ydd0, goal, goal_velocity, duration_s);
}

void MompPolicy::step(double dt_s) {
  if (!movement_) throw std::logic_error("MompPolicy::step: no movement started");
  movement_->step(dt_s);
}

const tp::Primitive& MompPolicy::movement() const {
  if (!movement_) throw std::logic_error("MompPolicy::movement: no movement started");
  return *movement_;
}

tp::Primitive& MompPolicy::movement() {
  if (!movement_) throw std::logic_error("MompPolicy::movement: no movement started");
  return *movement_;
}

double MompPolicy::effectiveMixed() const {
  const double s2 = c_.squaredNorm();
  return s2 > 0.0 ? 1.0 / s2 : 0.0;
}

int MompPolicy::learn(double reward) {
  if (!pending_) throw std::logic_error("MompPolicy::learn: no movement since the last update");
  if (!std::isfinite(reward))
    throw std::invalid_argument("momp reward: expected a finite value, got " +
                                std::to_string(reward));
  pending_ = false;
  if (config_.mode == MompMode::kUntrained) return 0;
  gating_.update(x_, c_, reward);
  gating_.observe(gamma_);
  ++updates_;
  return gating_.prune();
}

}  // namespace ttsim::learning
