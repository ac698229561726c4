#include "plugins/learning/agent_state.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "plugins/primitives/serialization.h"

namespace ttsim::learning {

namespace tp = ttsim::primitives;

namespace {

template <class Repeated>
Eigen::VectorXd toVector(const Repeated& r) {
  Eigen::VectorXd v(r.size());
  for (int i = 0; i < r.size(); ++i) v(i) = r.Get(i);
  return v;
}

template <class Repeated>
void fill(Repeated* r, const Eigen::Ref<const Eigen::VectorXd>& v) {
  r->Clear();
  r->Reserve(static_cast<int>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) r->Add(v(i));
}

// Loading turns a malformed state into std::runtime_error (Component::loadState's contract).
template <class F>
auto guarded(const char* what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string(what) + ": " + e.what());
  }
}

}  // namespace

proto::CrkrState toProto(const Crkr& crkr) {
  proto::CrkrState out;
  const CrkrConfig& c = crkr.config();
  auto* cfg = out.mutable_config();
  cfg->set_state_dim(static_cast<unsigned>(c.state_dim));
  cfg->set_output_dim(static_cast<unsigned>(c.output_dim));
  cfg->set_ridge(c.ridge);
  fill(cfg->mutable_kernel_length_scale(), c.length_scale);
  fill(cfg->mutable_prior_mean(), c.prior_mean);
  fill(cfg->mutable_exploration_scale(), c.exploration_scale);
  if (c.exploration_covariance.size() != 0) {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> e =
        c.exploration_covariance;
    fill(cfg->mutable_exploration_covariance(), Eigen::Map<const Eigen::VectorXd>(e.data(), e.size()));
  }
  if (c.kernel_projection.size() != 0) {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> p =
        c.kernel_projection;
    fill(cfg->mutable_kernel_projection(), Eigen::Map<const Eigen::VectorXd>(p.data(), p.size()));
  }
  if (c.prior_slope.size() != 0) {
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> b = c.prior_slope;
    fill(cfg->mutable_prior_slope(), Eigen::Map<const Eigen::VectorXd>(b.data(), b.size()));
    fill(cfg->mutable_prior_state(), c.prior_state);
  }
  for (int j = 0; j < crkr.size(); ++j) {
    auto* s = out.add_sample();
    fill(s->mutable_state(), crkr.states().row(j).transpose());
    fill(s->mutable_delta(), crkr.deltas().row(j).transpose());
    s->set_cost(crkr.costs()(j));
  }
  return out;
}

Crkr crkrFromProto(const proto::CrkrState& state) {
  return guarded("crkr state", [&] {
    const auto& cfg = state.config();
    CrkrConfig c;
    c.state_dim = static_cast<int>(cfg.state_dim());
    c.output_dim = static_cast<int>(cfg.output_dim());
    c.ridge = cfg.ridge();
    c.length_scale = toVector(cfg.kernel_length_scale());
    c.prior_mean = toVector(cfg.prior_mean());
    c.exploration_scale = toVector(cfg.exploration_scale());
    const int od = c.output_dim, sd = c.state_dim;
    if (cfg.exploration_covariance_size() != 0) {
      if (cfg.exploration_covariance_size() != od * od)
        throw std::invalid_argument("exploration_covariance: expected output_dim² values");
      const Eigen::VectorXd e = toVector(cfg.exploration_covariance());
      c.exploration_covariance =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              e.data(), od, od);
    }
    if (cfg.prior_slope_size() != 0) {
      if (cfg.prior_slope_size() != od * sd)
        throw std::invalid_argument("prior_slope: expected output_dim x state_dim values");
      const Eigen::VectorXd b = toVector(cfg.prior_slope());
      c.prior_slope =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              b.data(), od, sd);
      c.prior_state = toVector(cfg.prior_state());
    }
    if (cfg.kernel_projection_size() != 0) {
      if (sd <= 0 || cfg.kernel_projection_size() % sd != 0)
        throw std::invalid_argument("kernel_projection: expected a multiple of state_dim values");
      const Eigen::VectorXd p = toVector(cfg.kernel_projection());
      c.kernel_projection =
          Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
              p.data(), p.size() / sd, sd);
    }
    Crkr crkr(c);
    for (const auto& s : state.sample())
      crkr.add(toVector(s.state()), toVector(s.delta()), s.cost());
    return crkr;
  });
}

proto::BayesianRegressionState toProto(const BayesianRegression& r) {
  proto::BayesianRegressionState out;
  out.set_prior_precision(r.priorPrecision());
  out.set_noise_precision(r.noisePrecision());
  fill(out.mutable_prior_mean(), r.priorMean());
  const Eigen::MatrixXd& p = r.precision();
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    for (Eigen::Index j = 0; j < p.cols(); ++j) out.add_precision(p(i, j));
  }
  fill(out.mutable_information(), r.information());
  out.set_evidence(r.evidence());
  out.set_updates(r.updates());
  return out;
}

BayesianRegression regressionFromProto(const proto::BayesianRegressionState& s) {
  return guarded("regression state", [&] {
    const int p = s.prior_mean_size();
    if (s.precision_size() != p * p) {
      throw std::invalid_argument("precision: expected " + std::to_string(p * p) + " values, got " +
                                  std::to_string(s.precision_size()));
    }
    Eigen::MatrixXd precision(p, p);
    for (int i = 0; i < p; ++i) {
      for (int j = 0; j < p; ++j) precision(i, j) = s.precision(i * p + j);
    }
    return BayesianRegression(toVector(s.prior_mean()), s.prior_precision(), s.noise_precision(),
                              precision, toVector(s.information()), s.evidence(), s.updates());
  });
}

GatingExploration explorationFromProto(proto::GatingExploration e) {
  switch (e) {
    case proto::GATING_EXPLORATION_NONE:
      return GatingExploration::kNone;
    case proto::GATING_EXPLORATION_THOMPSON:
      return GatingExploration::kThompson;
    case proto::GATING_EXPLORATION_UCB:
      return GatingExploration::kUcb;
  }
  throw std::invalid_argument("gating exploration = " + std::to_string(static_cast<int>(e)) +
                              ": expected NONE, THOMPSON or UCB");
}

proto::GatingState toProto(const GatingNetwork& g) {
  proto::GatingState out;
  const GatingConfig& c = g.config();
  auto* cfg = out.mutable_config();
  fill(cfg->mutable_length_scale(), c.length_scale);
  cfg->set_prior_precision(c.prior_precision);
  cfg->set_noise_precision(c.noise_precision);
  cfg->set_reward_scale(c.reward_scale);
  cfg->set_locality_gain(c.locality_gain);
  cfg->set_prune_ratio(c.prune_ratio);
  cfg->set_prune_decay(c.prune_decay);
  cfg->set_prune_min_observations(c.prune_min_observations);
  cfg->set_bias_feature(c.bias_feature);
  cfg->set_fixed_locality(c.fixed_locality);
  cfg->set_exploration(static_cast<proto::GatingExploration>(c.exploration));
  cfg->set_exploration_scale(c.exploration_scale);
  out.set_dim(static_cast<unsigned>(g.dim()));
  for (int i = 0; i < g.size(); ++i) {
    for (int m = 0; m < g.dim(); ++m) out.add_centre(g.centres()(i, m));
    *out.add_primitive() = toProto(g.regression(i));
    out.add_pruned(g.pruned(i));
  }
  fill(out.mutable_peak(), g.peaks());
  out.set_observations(g.observations());
  return out;
}

namespace {

GatingConfig gatingConfigFromProto(const proto::GatingConfigProto& cfg) {
  GatingConfig c;
  c.length_scale = toVector(cfg.length_scale());
  c.prior_precision = cfg.prior_precision();
  c.noise_precision = cfg.noise_precision();
  c.reward_scale = cfg.reward_scale();
  c.locality_gain = cfg.locality_gain();
  c.prune_ratio = cfg.prune_ratio();
  c.prune_decay = cfg.prune_decay();
  c.prune_min_observations = cfg.prune_min_observations();
  c.bias_feature = cfg.bias_feature();
  c.fixed_locality = cfg.fixed_locality();
  c.exploration = explorationFromProto(cfg.exploration());
  c.exploration_scale = cfg.exploration_scale();
  return c;
}

}  // namespace

GatingNetwork gatingFromProto(const proto::GatingState& s) {
  return guarded("gating state", [&] {
    const int dim = static_cast<int>(s.dim());
    const int L = s.primitive_size();
    if (dim < 1 || s.centre_size() != L * dim) {
      throw std::invalid_argument("centre: expected " + std::to_string(L) + " x " +
                                  std::to_string(dim) + " values, got " +
                                  std::to_string(s.centre_size()));
    }
    Eigen::MatrixXd centres(L, dim);
    for (int i = 0; i < L; ++i) {
      for (int m = 0; m < dim; ++m) centres(i, m) = s.centre(i * dim + m);
    }
    std::vector<BayesianRegression> theta;
    for (const auto& r : s.primitive()) theta.push_back(regressionFromProto(r));
    std::vector<bool> pruned(s.pruned().begin(), s.pruned().end());
    return GatingNetwork(gatingConfigFromProto(s.config()), centres, std::move(theta),
                         std::move(pruned), toVector(s.peak()), s.observations());
  });
}

proto::MompState toProto(const MompPolicy& p) {
  proto::MompState out;
  *out.mutable_library() = tp::toProto(p.library(), "momp");
  *out.mutable_gating() = toProto(p.gating());
  out.set_mode(toProto(p.mode()));
  for (proto::AugmentedField f : p.config().fields) out.add_field(f);
  out.set_movements(p.movements());
  out.set_updates(p.updates());
  out.set_min_coefficient(p.config().min_coefficient);
  return out;
}

MompPolicy mompFromProto(const proto::MompState& s) {
  return guarded("momp state", [&] {
    MompConfig c;
    c.mode = fromProto(s.mode());
    c.fields.clear();
    for (int f : s.field()) c.fields.push_back(static_cast<proto::AugmentedField>(f));
    c.min_coefficient = s.min_coefficient();
    GatingNetwork gating = gatingFromProto(s.gating());
    c.gating = gating.config();
    return MompPolicy(tp::fromProto(s.library()), c, std::move(gating), s.movements(), s.updates());
  });
}

std::string serialize(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

void parse(const std::string& bytes, google::protobuf::Message& message, const std::string& what) {
  if (!message.ParseFromString(bytes)) {
    throw std::runtime_error(what + ": the saved state does not parse as " + message.GetTypeName());
  }
}

}  // namespace ttsim::learning
