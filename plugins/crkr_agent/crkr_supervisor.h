// CrKR as a supervisory level (IJRR 2013 Algorithm 1): given the state s it draws the
// meta-parameters δ ~ N(δ̄(s), Σ(s)), and once the movement they parametrise has been executed
// and scored it takes the cost and appends (s, δ, cost) to the model. This is the piece a MoMP
// agent calls to let CrKR choose the goal, velocity and timing that the mixture of primitives
// then generalises to (the crkr_player agent does the same with the analytic stroke generator).
//
// Protocol per trial: propose(s) → execute δ → report(cost) (learn) or discard() (not executed,
// or a phase without learning). At most one proposal is pending; the model changes only in
// report(). The random draw uses the caller's engine stream (EngineContext::rng(purpose)).
// Snapshot: state()/restore() (proto::CrkrState, the samples re-appended in order: the model is
// restored bit for bit); a pending proposal is not part of it (take snapshots between trials).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <utility>

#include "learning.pb.h"
#include "plugins/learning/crkr.h"

namespace ttsim::crkr_agent {

class CrkrSupervisor {
 public:
  /// @throws std::invalid_argument for a bad config (learning::CrkrConfig::validate).
  explicit CrkrSupervisor(learning::CrkrConfig config);
  /// Supervises with a model built elsewhere (e.g. rebuilt from demonstrations), nothing pending.
  explicit CrkrSupervisor(learning::Crkr model) : crkr_(std::move(model)) {}

  /// Draws δ for s into `delta` (size output_dim) and remembers (s, δ) as pending; returns
  /// σ²(s) of the draw. @throws std::logic_error if a proposal is already pending,
  /// std::invalid_argument on sizes.
  double propose(const Eigen::Ref<const Eigen::VectorXd>& state, RngStream& rng,
                 Eigen::Ref<Eigen::VectorXd> delta);
  /// The greedy choice δ̄(s) (no draw, nothing pending); returns σ²(s).
  double greedy(const Eigen::Ref<const Eigen::VectorXd>& state,
                Eigen::Ref<Eigen::VectorXd> delta) const;
  /// The pending proposal's cost (> 0, finite): appends (s, δ, cost). @throws std::logic_error
  /// without a pending proposal, std::invalid_argument for a bad cost (nothing is changed).
  void report(double cost);
  /// Drops the pending proposal without learning (no-op without one).
  void discard() { pending_.reset(); }
  bool pending() const { return pending_.has_value(); }

  /// Adds a sample directly (demonstrations: the teacher's δ for s with its cost).
  void addDemonstration(const Eigen::Ref<const Eigen::VectorXd>& state,
                        const Eigen::Ref<const Eigen::VectorXd>& delta, double cost);

  const learning::Crkr& crkr() const { return crkr_; }
  proto::CrkrState state() const;
  /// @throws std::runtime_error for a malformed state.
  void restore(const proto::CrkrState& state);

 private:
  struct Pending {
    Eigen::VectorXd state, delta;
  };
  learning::Crkr crkr_;
  std::optional<Pending> pending_;
};

}  // namespace ttsim::crkr_agent
