// The MoMP agent as a plugin (IJRR 2013 §2.1–2.2, §3.3, Algorithms 1–2): it plays table
// tennis on the world's arm with a movement library.
//
// Per ball:
//   1. the supervisory level (or CrKR, below) — the analytic player's planner (plugins/player/stroke.h
//      HitPlanner): from the ball prediction, the hitting point on the virtual hitting plane,
//      the racket velocity and normal that return the ball to the target, and by IK the joint
//      position and velocity at the hit: the meta-parameters δ and the augmented state
//      x = [hitting position, racket velocity] (§3.3.1: "the Cartesian position and velocity of
//      the expected hitting point"). Balls it cannot reach are ignored (§3.1), as by the
//      analytic player, and never learned from;
//   2. the gating network γ(x) chooses the mixture c (mode untrained | best | mix), and the
//      stroke's four submovements are the c-mixtures of the demonstrations' prepare, hit,
//      follow-through and return primitives, generalised to δ (mixed_stroke.h);
//   3. the stroke is rolled out and checked before it is sent (joint limits, velocity limits,
//      the links' distance from the table: §3.1, "the solutions ... were evaluated before
//      performing the motion"). A stroke that fails is not executed — the safety system would
//      have stopped it — and the trial is learned from as the miss it becomes;
//   4. as the prediction moves, the goal is changed online (same mixture), until
//      replan_cutoff_s before the hit;
//   5. at the end of the trial, in study phases with learning, Algorithm 1's gating update with
//      the referee's reward exp(−distance to target) (5 m for a miss), then pruning.
//
// Modes per study phase (config.phase_mode) and the single-primitive evaluation of P5
// (config.single) make the paper's protocols one `ttsim run` each. Cross-trial state (the
// gating network, counters) is the component's snapshot; the library is re-read from its file
// and checked against the snapshot's fingerprint.
//
// CrKR as the supervisory level (config.crkr, off by default; Algorithm 1): step 1 becomes
// CrKR's δ for the ball's state above the net — drawn in learning phases, greedy in the others
// — and step 5 adds CrKR's update from the ball–racket distance; the analytic planner
// demonstrates in config.crkr.demonstration_phase (the initial policy). See the proto.
//
// Reports: TrialRecord.agent (AgentTrialRecord) and metrics (prefixed with the instance name)
// executed, refused, primitive (the dominant stroke), mixed, effective_mixed, active, pruned;
// with CrKR also crkr_samples, crkr_cost, crkr_distance_m, crkr_variance.
#pragma once

#include <array>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "engine/plugin_registry.h"
#include "estimation.pb.h"
#include "log.pb.h"
#include "messages.pb.h"
#include "models/arm/arm_interface.h"
#include "momp_agent.pb.h"
#include "plugins/crkr_agent/crkr_agent.h"
#include "plugins/crkr_agent/crkr_supervisor.h"
#include "plugins/learning/momp.h"
#include "plugins/momp_agent/mixed_stroke.h"
#include "plugins/player/robot_table.h"
#include "plugins/player/stroke.h"

namespace ttsim::momp_agent {

class MompAgent final : public Component {
 public:
  /// @throws std::invalid_argument for a bad config or library (naming the field / stroke).
  MompAgent(std::string name, const proto::MompAgentConfig& config,
            std::vector<primitives::PrimitiveParameters> library, std::string library_where,
            arm::ArmInterface& arm, const proto::Scenario& scenario);
  ~MompAgent() override;

  void declare(Wiring& wiring) override;
  void onTrialStart(EngineContext& ctx) override;
  void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) override;
  std::string saveState() const override;
  void loadState(const std::string& bytes) override;

  const learning::MompPolicy& policy() const { return *stage_[kHit]; }
  /// CrKR, the supervisory level (config.crkr); null without it.
  const crkr_agent::CrkrSupervisor* crkr() const { return crkr_.get(); }
  const StrokeLibrary& library() const { return library_; }

 private:
  void onEstimate(EngineContext& ctx, const proto::BallEstimateMsg& m, bool awaited);
  // Mode of this trial's phase; -1 = the single-primitive evaluation.
  learning::MompMode phaseMode(const std::string& phase) const;
  // Checks the samples at or after `from_s` (a re-plan leaves the part before it unchanged).
  // On failure, *why says what and *at_s (if given) the time of the failing sample.
  bool check(const SampledTrajectory& s, double t_hit_s, double from_s, std::string* why,
             double* at_s = nullptr) const;
  // Checks a rolled-out stroke from `from_s` on. If the only problem comes after the hit
  // (finish_at_rest), the stroke brakes to a stop just after the hit instead, and that is
  // checked. Returns the trajectory to command,
  // or null with *why set.
  std::shared_ptr<const SampledTrajectory> checked(std::shared_ptr<const SampledTrajectory> traj,
                                                   double t_hit_s, double from_s,
                                                   std::string* why);
  double tableDistance(const Vector7d& q) const;
  // Builds, rolls out and checks the stroke mixed with c for plan h from tick t0 and commands it
  // to the arm; false (and the reason refused) if the checks or the arm refuse it.
  bool tryStroke(const player::HitPlan& h, const Eigen::VectorXd& c, double t0);
  // The gate's update for its last selection with reward r, recording what it pruned.
  void learnNow(double reward);
  double nextTick_s(double t_s) const;
  // CrKR: the plan of δ (crkr_delta_) and the ball–racket distance at its hitting time,
  // measured at the first control tick after it (re-scheduled when the plan moves).
  player::HitPlan crkrPlan() const;
  void scheduleCrkrEvaluation(EngineContext& ctx);
  Eigen::Vector3d ballAt(double t_s) const;
  // At the trial's end: CrKR's sample (demonstration or report/discard) and its record.
  void finishCrkrTrial(EngineContext& ctx);

  proto::MompAgentConfig cfg_;
  arm::ArmInterface& arm_;
  StrokeLibrary library_;
  std::string fingerprint_;  // of the library, checked on loadState
  // One policy per stage over the same strokes; the hit stage's gate is the one that learns.
  std::array<std::unique_ptr<learning::MompPolicy>, kStages> stage_;
  player::HitPlanner planner_;
  Vector7d rest_, qd_max_, q_min_, q_max_;
  player::RobotTableModel table_;
  double clearance_m_ = 0.0;
  double period_s_ = 0.002;
  std::int64_t rate_hz_ = 500;
  std::uint64_t single_trials_ = 0;  // trials seen in the single-evaluation phase
  // Per evaluated stroke j (library index singleIndex(j)): returns and trials alone.
  std::vector<std::uint32_t> single_success_, single_count_;
  int singleIndex(std::uint64_t j) const;
  // replay_own: the stroke demonstrated in each trial (trial index -> stroke), from provenance.
  std::map<std::uint32_t, int> demo_trial_;

  // CrKR as the supervisory level (config.crkr; null without it) and its validated config.
  std::unique_ptr<crkr_agent::CrkrSupervisor> crkr_;
  proto::CrkrAgentConfig crkr_cfg_;
  player::FlightModel flight_;  // the planner's, for s at the net and the ball at the hit
  double net_y_m_ = 0.0;
  bool crkr_prior_rebuilt_ = false;  // rebuilt with the demonstrations' prior (snapshot)

  // Per trial.
  bool single_ = false;
  // CrKR's part: demonstrating (planner's δ) or supervising (CrKR's δ); s decided, the
  // distance measured; the latest hitting-plane prediction (the ball the racket must meet).
  bool crkr_demo_ = false, crkr_trial_ = false, crkr_decided_ = false, crkr_evaluated_ = false;
  crkr_agent::Vector6d crkr_s_ = crkr_agent::Vector6d::Zero();
  Eigen::VectorXd crkr_delta_;
  double crkr_t_net_s_ = 0.0, crkr_variance_ = 0.0, crkr_distance_m_ = 0.0;
  Eigen::Vector3d ball_p_ = Eigen::Vector3d::Zero(), ball_v_ = Eigen::Vector3d::Zero();
  double ball_t_s_ = 0.0;
  TimerId crkr_timer_ = 0;
  int single_index_ = -1, single_slot_ = -1;
  std::optional<MixedStroke> stroke_;
  std::shared_ptr<const SampledTrajectory> trajectory_;
  player::HitPlan plan_;
  bool executed_ = false, selected_ = false;
  // Why the stroke of this trial was refused: the first attempt's reason (the later attempts of
  // a refused ball are retries on the next estimates), the last one's and how many there were.
  std::string refused_, last_refusal_;
  int attempts_ = 0;
  int refusal_updates_ = 0;  // refusals learned at once in this trial
  void refuse(std::string why) {
    if (refused_.empty()) refused_ = why;
    last_refusal_ = std::move(why);
    ++attempts_;
  }
  int replans_ = 0;
  int finishes_ = 0;  // strokes braked after the hit instead (finish_at_rest)
  double last_replan_s_ = 0.0;
  TimerId await_timer_ = 0;
  double racket_distance_m_ = -1.0;
  proto::AgentTrialRecord rec_;
};

/// Register "momp_player". @throws std::logic_error if already registered.
void registerMompAgentPlugin(PluginRegistry& registry);

}  // namespace ttsim::momp_agent
