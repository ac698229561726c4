#include "plugins/crkr_agent/crkr_supervisor.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "plugins/learning/agent_state.h"

namespace ttsim::crkr_agent {

CrkrSupervisor::CrkrSupervisor(learning::CrkrConfig config) : crkr_(std::move(config)) {}

double CrkrSupervisor::propose(const Eigen::Ref<const Eigen::VectorXd>& state, RngStream& rng,
                               Eigen::Ref<Eigen::VectorXd> delta) {
  if (pending_) throw std::logic_error("CrkrSupervisor::propose: a proposal is already pending");
  const double variance = crkr_.variance(state);  // checks the state's size
  if (delta.size() != crkr_.config().output_dim) {
    throw std::invalid_argument("CrkrSupervisor delta: expected " +
                                std::to_string(crkr_.config().output_dim) + ", got " +
                                std::to_string(delta.size()));
  }
  crkr_.sample(state, rng, delta);
  pending_ = Pending{state, delta};
  return variance;
}

double CrkrSupervisor::greedy(const Eigen::Ref<const Eigen::VectorXd>& state,
                              Eigen::Ref<Eigen::VectorXd> delta) const {
  return crkr_.predict(state, delta);
}

void CrkrSupervisor::report(double cost) {
  if (!pending_) throw std::logic_error("CrkrSupervisor::report: no pending proposal");
  crkr_.add(pending_->state, pending_->delta, cost);  // throws before changing anything
  pending_.reset();
}

void CrkrSupervisor::addDemonstration(const Eigen::Ref<const Eigen::VectorXd>& state,
                                      const Eigen::Ref<const Eigen::VectorXd>& delta,
                                      double cost) {
  crkr_.add(state, delta, cost);
}

proto::CrkrState CrkrSupervisor::state() const { return learning::toProto(crkr_); }

void CrkrSupervisor::restore(const proto::CrkrState& state) {
  crkr_ = learning::crkrFromProto(state);
  pending_.reset();
}

}  // namespace ttsim::crkr_agent
