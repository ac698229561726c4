#include "plugins/primitives/serialization.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <google/protobuf/text_format.h>

namespace ttsim::primitives {

namespace {

template <typename Field>
Eigen::VectorXd toVector(const Field& f) {
  Eigen::VectorXd v(f.size());
  for (int i = 0; i < f.size(); ++i) v(i) = f.Get(i);
  return v;
}

void require(bool has, const std::string& field) {
  if (!has) throw std::invalid_argument("DmpModel." + field + ": expected a value, got none");
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

proto::DmpModel toProto(const PrimitiveParameters& p) {
  proto::DmpModel m;
  m.set_name(p.name);
  m.set_formulation(toProto(p.formulation));
  m.set_alpha_y(p.alpha_y);
  m.set_beta_y(p.beta_y);
  m.set_alpha_z(p.alpha_z);
  m.set_duration_s(p.duration_s);
  m.set_scale_forcing(p.scale_forcing);
  m.set_substeps(static_cast<uint32_t>(p.substeps));
  auto* basis = m.mutable_basis();
  for (int j = 0; j < p.basis.size(); ++j) {
    basis->add_centre(p.basis.centres()(j));
    basis->add_width(p.basis.widths()(j));
  }
  basis->set_overlap(p.basis.overlap());
  for (int d = 0; d < p.dofs(); ++d) {
    auto* dof = m.add_dof();
    if (!p.dof_names.empty()) dof->set_name(p.dof_names[static_cast<size_t>(d)]);
    for (int j = 0; j < p.weights.cols(); ++j) dof->add_weight(p.weights(d, j));
    dof->set_start_position_rad(p.start_position(d));
    dof->set_start_velocity_rad_s(p.start_velocity(d));
    dof->set_start_acceleration_rad_s2(p.start_acceleration(d));
    dof->set_goal_position_rad(p.goal_position(d));
    dof->set_goal_velocity_rad_s(p.goal_velocity(d));
    dof->set_goal_acceleration_rad_s2(p.goal_acceleration(d));
    dof->set_amplitude_rad(p.amplitude(d));
  }
  *m.mutable_augmented_state() = p.augmented_state;
  *m.mutable_provenance() = p.provenance;
  return m;
}

PrimitiveParameters fromProto(const proto::DmpModel& m) {
  require(m.has_formulation(), "formulation");
  require(m.has_alpha_y(), "alpha_y");
  require(m.has_beta_y(), "beta_y");
  require(m.has_alpha_z(), "alpha_z");
  require(m.has_duration_s(), "duration_s");
  require(m.has_basis(), "basis");
  PrimitiveParameters p;
  p.name = m.name();
  p.formulation = fromProto(m.formulation());
  p.alpha_y = m.alpha_y();
  p.beta_y = m.beta_y();
  p.alpha_z = m.alpha_z();
  p.duration_s = m.duration_s();
  p.scale_forcing = m.scale_forcing();
  p.substeps = static_cast<int>(m.substeps());
  p.basis = GaussianBasis(toVector(m.basis().centre()), toVector(m.basis().width()), m.basis().overlap());
  const int n = m.dof_size();
  const int nb = p.basis.size();
  if (n < 1) throw std::invalid_argument("DmpModel.dof: expected >= 1, got 0");
  p.weights.resize(n, nb);
  for (auto* v : {&p.start_position, &p.start_velocity, &p.start_acceleration, &p.goal_position,
                  &p.goal_velocity, &p.goal_acceleration, &p.amplitude}) {
    v->resize(n);
  }
  bool any_name = false;
  for (int d = 0; d < n; ++d) {
    const auto& dof = m.dof(d);
    const std::string where = "dof[" + std::to_string(d) + "].";
    if (dof.weight_size() != nb) {
      throw std::invalid_argument("DmpModel." + where + "weight: expected " + std::to_string(nb) +
                                  ", got " + std::to_string(dof.weight_size()));
    }
    for (int j = 0; j < nb; ++j) p.weights(d, j) = dof.weight(j);
    require(dof.has_start_position_rad(), where + "start_position_rad");
    require(dof.has_goal_position_rad(), where + "goal_position_rad");
    require(dof.has_amplitude_rad(), where + "amplitude_rad");
    p.start_position(d) = dof.start_position_rad();
    p.start_velocity(d) = dof.start_velocity_rad_s();
    p.start_acceleration(d) = dof.start_acceleration_rad_s2();
    p.goal_position(d) = dof.goal_position_rad();
    p.goal_velocity(d) = dof.goal_velocity_rad_s();
    p.goal_acceleration(d) = dof.goal_acceleration_rad_s2();
    p.amplitude(d) = dof.amplitude_rad();
    any_name = any_name || dof.has_name();
  }
  if (any_name) {
    for (int d = 0; d < n; ++d) p.dof_names.push_back(m.dof(d).name());
  }
  p.augmented_state = m.augmented_state();
  p.provenance = m.provenance();
  p.validate();
  return p;
}

proto::DmpLibrary toProto(const std::vector<PrimitiveParameters>& library, const std::string& name) {
  proto::DmpLibrary out;
  out.set_name(name);
  for (const auto& p : library) *out.add_primitive() = toProto(p);
  return out;
}

std::vector<PrimitiveParameters> fromProto(const proto::DmpLibrary& library) {
  std::vector<PrimitiveParameters> out;
  for (int i = 0; i < library.primitive_size(); ++i) {
    try {
      out.push_back(fromProto(library.primitive(i)));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("DmpLibrary.primitive[" + std::to_string(i) + "]: " + e.what());
    }
  }
  return out;
}

void writeLibrary(const proto::DmpLibrary& library, const std::string& path) {
  // The folder is made as `ttsim run --out` makes its own: a study's first step writes its
  // library into a fresh output tree (scripts/paper_results.py, out/paper/libraries/).
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) throw std::runtime_error(path + ": cannot create its folder: " + ec.message());
  std::ofstream os(path, std::ios::binary);
  if (!os) throw std::runtime_error(path + ": cannot open for writing");
  if (endsWith(path, ".pbtxt")) {
    std::string text;
    if (!google::protobuf::TextFormat::PrintToString(library, &text)) {
      throw std::runtime_error(path + ": text serialisation failed");
    }
    os << text;
  } else if (!library.SerializeToOstream(&os)) {
    throw std::runtime_error(path + ": serialisation failed");
  }
  if (!os) throw std::runtime_error(path + ": write failed");
}

proto::DmpLibrary readLibrary(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw std::runtime_error(path + ": cannot open");
  proto::DmpLibrary lib;
  if (endsWith(path, ".pbtxt")) {
    std::stringstream ss;
    ss << is.rdbuf();
    if (!google::protobuf::TextFormat::ParseFromString(ss.str(), &lib)) {
      throw std::runtime_error(path + ": not a DmpLibrary in text format");
    }
  } else if (!lib.ParseFromIstream(&is)) {
    throw std::runtime_error(path + ": not a DmpLibrary in binary format");
  }
  return lib;
}

}  // namespace ttsim::primitives
