#include "plugins/momp_agent/mixed_stroke.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "models/arm/trajectory.h"

namespace ttsim::momp_agent {

namespace tp = ttsim::primitives;

namespace {

// A stroke's preparing stage must last at least this long, else the hit starts at once.
constexpr double kMinPrepareS = 0.1;
// The hitting movement needs at least this long.
constexpr double kMinHitS = 0.1;

}  // namespace

const char* stageName(int stage) {
  switch (stage) {
    case kPrepare: return "prepare";
    case kHit: return "hit";
    case kFollow: return "follow_through";
    case kReturn: return "return";
    default: return "?";
  }
}

StrokeLibrary groupStrokes(const std::vector<tp::PrimitiveParameters>& primitives,
                           int max_strokes, const std::string& where) {
  std::vector<std::string> order;
  std::map<std::string, std::array<int, kStages>> index;
  for (int k = 0; k < static_cast<int>(primitives.size()); ++k) {
    const tp::PrimitiveParameters& p = primitives[static_cast<std::size_t>(k)];
    const std::string& src = p.provenance.source();
    int s = -1;
    for (int i = 0; i < kStages; ++i) {
      if (p.provenance.segment() == stageName(i)) s = i;
    }
    if (s < 0) {
      throw std::invalid_argument(where + ": primitive " + std::to_string(k) + " (" + p.name +
                                  "): provenance.segment \"" + p.provenance.segment() +
                                  "\": expected prepare, hit, follow_through or return");
    }
    auto it = index.find(src);
    if (it == index.end()) {
      order.push_back(src);
      it = index.emplace(src, std::array<int, kStages>{-1, -1, -1, -1}).first;
    }
    if (it->second[static_cast<std::size_t>(s)] >= 0) {
      throw std::invalid_argument(where + ": stroke \"" + src + "\" has two " + stageName(s) +
                                  " primitives");
    }
    it->second[static_cast<std::size_t>(s)] = k;
  }
  StrokeLibrary lib;
  for (const std::string& src : order) {
    if (max_strokes > 0 && lib.size() >= max_strokes) break;
    const auto& idx = index.at(src);
    for (int s = 0; s < kStages; ++s) {
      if (idx[static_cast<std::size_t>(s)] < 0) {
        throw std::invalid_argument(where + ": stroke \"" + src + "\" has no " + stageName(s) +
                                    " primitive (expected prepare, hit, follow_through, return)");
      }
    }
    for (int s = 0; s < kStages; ++s) {
      lib.stage[static_cast<std::size_t>(s)].push_back(
          primitives[static_cast<std::size_t>(idx[static_cast<std::size_t>(s)])]);
    }
    lib.source.push_back(src);
  }
  if (lib.size() == 0) throw std::invalid_argument(where + ": no strokes in the library");
  return lib;
}

SampledTrajectory::SampledTrajectory(std::vector<Sample> samples) : s_(std::move(samples)) {
  if (s_.size() < 2) throw std::invalid_argument("SampledTrajectory: expected >= 2 samples");
  for (std::size_t k = 1; k < s_.size(); ++k) {
    if (!(s_[k].t_s > s_[k - 1].t_s)) {
      throw std::invalid_argument("SampledTrajectory: sample times must increase (sample " +
                                  std::to_string(k) + ")");
    }
  }
}

void SampledTrajectory::evaluate(double t, Vector7d& q, Vector7d& qd, Vector7d& qdd) const {
  if (t <= s_.front().t_s) {
    q = s_.front().q;
    qd = s_.front().qd;
    qdd = s_.front().qdd;
    return;
  }
  if (t >= s_.back().t_s) {
    q = s_.back().q;
    qd.setZero();
    qdd.setZero();
    return;
  }
  const auto it = std::upper_bound(s_.begin(), s_.end(), t,
                                   [](double v, const Sample& s) { return v < s.t_s; });
  const Sample& b = *it;
  const Sample& a = *(it - 1);
  // The quintic with a's and b's states at its ends (arm::QuinticTrajectory, no allocation).
  const arm::QuinticTrajectory seg(a.t_s, b.t_s - a.t_s, a.q, a.qd, a.qdd, b.q, b.qd, b.qdd);
  seg.evaluate(t, q, qd, qdd);
}

MixedStroke::MixedStroke(const std::array<const learning::MompPolicy*, kStages>& policies,
                         const StrokeLibrary& library, Eigen::VectorXd c, double t0_s,
                         const Vector7d& q0, const Vector7d& qd0, const Vector7d& qdd0,
                         const Goal& goal, const Vector7d& rest, const Vector7d& q_lo,
                         const Vector7d& q_hi, double period_s)
    : policy_(policies), c_(std::move(c)), t0_(t0_s), period_(period_s), q0_(q0), qd0_(qd0),
      qdd0_(qdd0), rest_(rest), q_lo_(q_lo), q_hi_(q_hi) {
  const int L = library.size();
  if (c_.size() != L || !(c_.minCoeff() >= 0.0) || !(c_.sum() > 0.0)) {
    throw std::invalid_argument("MixedStroke: expected " + std::to_string(L) +
                                " non-negative coefficients with a positive sum");
  }
  if (!(period_s > 0.0)) throw std::invalid_argument("MixedStroke: period must be > 0");
  for (const auto* p : policy_) {
    if (p == nullptr || p->size() != L) {
      throw std::invalid_argument("MixedStroke: every stage needs a policy over the library");
    }
  }
  c_ /= c_.sum();
  back_.setZero();
  hit_.setZero();
  follow_.setZero();
  hit_s_ = follow_s_ = return_s_ = 0.0;
  for (int i = 0; i < L; ++i) {
    const double w = c_(i);
    if (w == 0.0) continue;
    const auto& pp = library.stage[kPrepare][static_cast<std::size_t>(i)];
    const auto& ph = library.stage[kHit][static_cast<std::size_t>(i)];
    const auto& pf = library.stage[kFollow][static_cast<std::size_t>(i)];
    const auto& pr = library.stage[kReturn][static_cast<std::size_t>(i)];
    back_ += w * Vector7d(pp.goal_position);
    hit_ += w * Vector7d(ph.goal_position);
    follow_ += w * Vector7d(pf.goal_position);
    hit_s_ += w * ph.duration_s;
    follow_s_ += w * pf.duration_s;
    return_s_ += w * pr.duration_s;
  }
  const double lead = goal.t_hit_s - t0_;
  if (lead < kMinHitS) {
    throw std::invalid_argument("MixedStroke: too late: " + std::to_string(lead) +
                                " s before the hit");
  }
  prepare_ = lead - hit_s_ >= kMinPrepareS;
  changes_.push_back({0, goal});
}

Vector7d MixedStroke::shifted(int stage, const Goal& g) const {
  const Vector7d delta = g.q_hit - hit_;
  return ((stage == kPrepare ? back_ : follow_) + delta).cwiseMax(q_lo_).cwiseMin(q_hi_);
}

bool MixedStroke::changeGoal(double t_s, const Goal& goal) {
  const long k = std::lround((t_s - t0_) / period_);
  if (k <= changes_.back().tick || std::abs(tickTime(k) - t_s) > 1e-9) return false;
  const double t_hit_old = changes_.back().goal.t_hit_s;
  if (t_s > t_hit_old - period_ || t_s > goal.t_hit_s - period_) return false;
  // The stage t_s falls in under the goals so far: the preparing stage ends at t_hit − T_hit
  // under the goal in effect (approximately: the roll-out decides; a change that would leave
  // less than a period in its stage is refused).
  // A change inside the preparing stage needs a period left in it under both goals: the
  // primitive running it cannot take a new goal in its last instants (Primitive::changeGoal).
  if (prepare_ && t_s < t_hit_old - hit_s_ + period_) {
    if (t_s > t_hit_old - hit_s_ - period_ || goal.t_hit_s - hit_s_ < t_s + period_) return false;
  }
  changes_.push_back({k, goal});
  return true;
}

std::shared_ptr<const SampledTrajectory> MixedStroke::rollOut() const {
  std::vector<SampledTrajectory::Sample> out;
  out.reserve(static_cast<std::size_t>((goal().t_hit_s - t0_ + follow_s_ + return_s_) / period_) +
              8);
  out.push_back({t0_, q0_, qd0_, qdd0_});
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  long tick = 0;                 // last tick reached
  double now = t0_;
  std::size_t next_change = 1;   // changes_[0] is the initial goal
  Goal g = changes_.front().goal;

  auto record = [&](const tp::Primitive& p) {
    const Vector7d q = p.position(), qd = p.velocity(), qdd = p.acceleration();
    if (!q.allFinite() || !qd.allFinite() || !qdd.allFinite()) {
      throw std::runtime_error("MixedStroke: a mixed primitive produced non-finite values at t = " +
                               std::to_string(now) + " s");
    }
    out.push_back({now, q, qd, qdd});
  };
  // Steps `p` (started at `begin`) to end(), on the tick grid, applying goal changes at their
  // ticks with `apply` (which may move end()).
  auto run = [&](tp::Primitive& p, double begin, const std::function<double()>& end,
                 const std::function<void(tp::Primitive&, double)>& apply) {
    while (now < end() - 1e-12) {
      const double next_tick = tickTime(tick + 1);
      const double t_next = std::min(next_tick, end());
      p.step(t_next - now);
      now = t_next;
      if (t_next == next_tick || std::abs(t_next - next_tick) < 1e-12) {
        ++tick;
        now = next_tick;
        while (next_change < changes_.size() && changes_[next_change].tick == tick) {
          g = changes_[next_change++].goal;
          if (now < end() - 1e-12) {
            try {
              apply(p, now - begin);
            } catch (const std::logic_error& e) {  // a change changeGoal() should have refused
              throw std::runtime_error(std::string("MixedStroke: goal change at t = ") +
                                       std::to_string(now) + " s: " + e.what());
            }
          }
        }
      }
      record(p);
    }
  };

  Vector7d y = q0_, yd = qd0_, ydd = qdd0_;
  auto state = [&](const tp::Primitive& p) {
    y = p.position();
    yd = p.velocity();
    ydd = p.acceleration();
  };
  // Preparing: to the shifted backswing, at rest, when the hitting movement must start.
  if (prepare_) {
    const Vector7d goal = shifted(kPrepare, g);
    tp::Primitive p(policy_[kPrepare]->collapse(c_, y, goal));
    p.start(y, yd, ydd, goal, zero, g.t_hit_s - hit_s_ - t0_);
    run(p, t0_, [&] { return g.t_hit_s - hit_s_; },
        [&](tp::Primitive& pr, double elapsed) {
          pr.changeGoal(shifted(kPrepare, g), zero);
          const double d = g.t_hit_s - hit_s_ - t0_;
          if (d >= elapsed + tp::kMinReplanHorizonS) pr.changeDuration(d);
        });
    state(p);
  }
  // Hitting: to (q_hit, q̇_hit) at t_hit.
  {
    const double begin = now;
    tp::Primitive p(policy_[kHit]->collapse(c_, y, g.q_hit));
    p.start(y, yd, ydd, g.q_hit, g.qd_hit, g.t_hit_s - begin);
    run(p, begin, [&] { return g.t_hit_s; },
        [&](tp::Primitive& pr, double elapsed) {
          pr.changeGoal(g.q_hit, g.qd_hit);
          const double d = g.t_hit_s - begin;
          if (d >= elapsed + tp::kMinReplanHorizonS) pr.changeDuration(d);
        });
    state(p);
  }
  // Follow-through and return: no goal changes after the hit.
  const auto none = [](tp::Primitive&, double) {};
  {
    const double begin = now;
    const Vector7d goal = shifted(kFollow, g);
    tp::Primitive p(policy_[kFollow]->collapse(c_, y, goal));
    p.start(y, yd, ydd, goal, zero, follow_s_);
    run(p, begin, [&] { return begin + follow_s_; }, none);
    state(p);
  }
  {
    const double begin = now;
    tp::Primitive p(policy_[kReturn]->collapse(c_, y, rest_));
    p.start(y, yd, ydd, rest_, zero, return_s_);
    run(p, begin, [&] { return begin + return_s_; }, none);
  }
  return std::make_shared<SampledTrajectory>(std::move(out));
}

}  // namespace ttsim::momp_agent
