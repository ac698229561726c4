#include "models/arm/table_guard.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ttsim::arm {
namespace {

Eigen::Vector3d vec(const proto::Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

struct TableGuard::Impl {
  struct Geometry {
    std::string name;
    int link = 0;                      // 1..7: the frame it is fixed in
    std::shared_ptr<fcl::CollisionGeometryd> shape;
    Eigen::Isometry3d X_LG;            // geometry frame in the link frame
    Eigen::Vector3d center_L;          // bounding-sphere centre (link frame)
    double bound_radius = 0.0;
    // For the box bound: a capsule's (or sphere's) segment a_L..b_L and radius, or the
    // racket cylinder's axis, radius and half thickness (link frame).
    bool cylinder = false;
    Eigen::Vector3d a_L = Eigen::Vector3d::Zero(), b_L = Eigen::Vector3d::Zero();
    Eigen::Vector3d axis_L = Eigen::Vector3d::UnitZ();
    double radius = 0.0, half_thickness = 0.0;
  };
  std::vector<Geometry> geoms;
  std::shared_ptr<fcl::Boxd> box;
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_lo, box_hi;

  // Point-to-box distance (0 inside).
  double pointBox(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = (box_lo - p).cwiseMax(p - box_hi).cwiseMax(0.0);
    return d.norm();
  }

  // Distance between the geometry's axis-aligned bounding box in W and the table box: a
  // lower bound on the geometry's distance (the box contains it). Per axis, the gap between
  // the two intervals; a capsule is its segment's box grown by the radius (the Euclidean
  // gap less the radius bounds every point of it); a cylinder of radius ρ and half
  // thickness h about the unit axis n reaches ρ√(1 − n_a²) + h|n_a| from its centre along
  // world axis a (its support function).
  double boxBound(const Geometry& g, const Eigen::Isometry3d& X_WL) const {
    Eigen::Vector3d lo, hi;
    double grow = 0.0;
    if (g.cylinder) {
      const Eigen::Vector3d c = X_WL * g.center_L;
      const Eigen::Vector3d n = X_WL.linear() * g.axis_L;
      const Eigen::Vector3d e =
          g.radius * (Eigen::Vector3d::Ones() - n.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt() +
          g.half_thickness * n.cwiseAbs();
      lo = c - e;
      hi = c + e;
    } else {
      const Eigen::Vector3d a = X_WL * g.a_L, b = X_WL * g.b_L;
      lo = a.cwiseMin(b);
      hi = a.cwiseMax(b);
      grow = g.radius;
    }
    const Eigen::Vector3d gap = (box_lo - hi).cwiseMax(lo - box_hi).cwiseMax(0.0);
    return gap.norm() - grow;
  }

  double exact(const Geometry& g, const Eigen::Isometry3d& X_WL) const {
    fcl::DistanceRequestd req;
    req.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::DistanceResultd res;
    const fcl::Transform3d X_WG = X_WL * g.X_LG;
    fcl::distance(g.shape.get(), X_WG, box.get(), X_WT, req, res);
    return res.min_distance < 0.0 ? 0.0 : res.min_distance;
  }
};

TableGuard::TableGuard(const proto::ArmParams& p, const TableBox& t)
    : impl_(std::make_unique<Impl>()), table_(t) {
  if (!(t.length_m > 0 && t.width_m > 0 && t.thickness_m > 0)) {
    throw std::invalid_argument("TableGuard: table sizes must be > 0");
  }
  Impl& m = *impl_;
  m.box = std::make_shared<fcl::Boxd>(t.width_m, t.length_m, t.thickness_m);
  m.X_WT.translation() = t.center_W_m();
  m.box_lo = t.center_W_m() - 0.5 * t.size_m();
  m.box_hi = t.center_W_m() + 0.5 * t.size_m();

  for (int i = 0; i < p.joint_size(); ++i) {
    const auto& j = p.joint(i);
    for (int c = 0; c < j.collision_size(); ++c) {
      const auto& cap = j.collision(c);
      const Eigen::Vector3d a = vec(cap.a_m()), b = vec(cap.b_m());
      const double len = (b - a).norm();
      Impl::Geometry g;
      g.name = j.name() + "#" + std::to_string(c);
      g.link = i + 1;
      g.X_LG = Eigen::Isometry3d::Identity();
      g.X_LG.translation() = 0.5 * (a + b);
      if (len < 1e-9) {
        g.shape = std::make_shared<fcl::Sphered>(cap.radius_m());
      } else {
        // FCL capsules run along their local z, centred: rotate z onto (b − a).
        g.X_LG.linear() =
            Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a) / len)
                .toRotationMatrix();
        g.shape = std::make_shared<fcl::Capsuled>(cap.radius_m(), len);
      }
      g.center_L = 0.5 * (a + b);
      g.bound_radius = 0.5 * len + cap.radius_m();
      g.a_L = a;
      g.b_L = b;
      g.radius = cap.radius_m();
      m.geoms.push_back(std::move(g));
    }
  }
  // The racket blade: a cylinder about the normal (z of the racket frame) at its centre.
  {
    const auto& r = p.racket();
    const Eigen::Vector3d n = vec(r.normal_in_flange());
    Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - n.dot(Eigen::Vector3d::UnitZ()) * n;
    x.normalize();
    Impl::Geometry g;
    g.name = "racket";
    g.link = 7;
    g.X_LG = Eigen::Isometry3d::Identity();
    g.X_LG.linear().col(0) = x;
    g.X_LG.linear().col(1) = n.cross(x);
    g.X_LG.linear().col(2) = n;
    g.X_LG.translation() = vec(r.center_in_flange_m());
    g.shape = std::make_shared<fcl::Cylinderd>(r.radius_m(), r.thickness_m());
    g.center_L = g.X_LG.translation();
    g.bound_radius = std::hypot(r.radius_m(), 0.5 * r.thickness_m());
    g.cylinder = true;
    g.axis_L = n;
    g.radius = r.radius_m();
    g.half_thickness = 0.5 * r.thickness_m();
    m.geoms.push_back(std::move(g));
  }
  // Reach of joint j (it turns frame j+1 and everything after about the z axis of frame j,
  // through frame j's origin): a point of a geometry on link L > j is within
  // Σ_{m=j}^{L-1} |t_m| + |c_L| + r of that origin, |t_m| = √(a_m² + d_m²) the DH
  // translation of frame m+1 in frame m whatever θ, c_L the bounding-sphere centre in the
  // link frame, r its radius.
  std::array<double, 8> dh_t{};
  for (int j = 0; j < 7 && j < p.joint_size(); ++j) {
    dh_t[j] = std::hypot(p.joint(j).dh_a_m(), p.joint(j).dh_d_m());
  }
  for (const auto& g : m.geoms) {
    for (int j = 0; j < g.link; ++j) {
      double reach = g.center_L.norm() + g.bound_radius;
      for (int k = j; k < g.link; ++k) reach += dh_t[k];
      reach_m_[j] = std::max(reach_m_[j], reach);
    }
  }
}

double TableGuard::displacementBound_m(const Eigen::Matrix<double, 7, 1>& dq) const {
  double b = 0.0;
  for (int j = 0; j < 7; ++j) b += reach_m_[j] * std::abs(dq[j]);
  return b;
}

TableGuard::~TableGuard() = default;

TableBox tableBoxFromWorld(const proto::World& w) {
  TableBox t;
  if (w.has_base_height_m()) t.base_above_floor_m = w.base_height_m();
  if (w.has_table()) {
    const auto& tb = w.table();
    if (tb.has_length_m()) t.length_m = tb.length_m();
    if (tb.has_width_m()) t.width_m = tb.width_m();
    if (tb.has_height_m()) t.top_above_floor_m = tb.height_m();
    if (tb.has_distance_m()) t.near_edge_distance_m = tb.distance_m();
  }
  return t;
}

DhChain::DhChain(const proto::ArmParams& p) {
  const Eigen::Quaterniond q_base(p.base_qw(), p.base_qx(), p.base_qy(), p.base_qz());
  X_W0_ = Eigen::Isometry3d::Identity();
  X_W0_.linear() = q_base.toRotationMatrix();
  X_W0_.translation() = X_W0_.linear() * Eigen::Vector3d(0.0, 0.0, p.base_to_shoulder_m());
  for (int i = 0; i < 7; ++i) {
    const auto& j = p.joint(i);
    a_[i] = j.dh_a_m();
    d_[i] = j.dh_d_m();
    ca_[i] = std::cos(j.dh_alpha_rad());
    sa_[i] = std::sin(j.dh_alpha_rad());
    offset_[i] = j.dh_theta_offset_rad();
  }
}

void DhChain::frames(const Eigen::Matrix<double, 7, 1>& q,
                     std::array<Eigen::Isometry3d, 8>& X_W) const {
  // X_{i-1,i} = Rz(θ) Tz(d) Tx(a) Rx(α), X_W[i+1] = X_W[i] X_{i,i+1}. The product is written
  // out on the 4x4 storage (the guard and racketAt call this ~600k times in a default run):
  // the same products and sums, in the order Eigen's Isometry3d product evaluates them
  // (rows 0-1 as ((p0 x0 + p1 x1) + p2 x2), row 2 as p0 x0 + (p1 x1 + p2 x2)), so the frames
  // are the same bit for bit (tests/models/arm: DhChainMatchesTheIsometryProductBitForBit).
  X_W[0] = X_W0_;
  for (int i = 0; i < 7; ++i) {
    const double th = q[i] + offset_[i], ct = std::cos(th), st = std::sin(th);
    const double ca = ca_[i], sa = sa_[i];
    const double X[3][3] = {{ct, -st * ca, st * sa}, {st, ct * ca, -ct * sa}, {0.0, sa, ca}};
    const double t[3] = {a_[i] * ct, a_[i] * st, d_[i]};
    const Eigen::Matrix4d& P = X_W[i].matrix();
    Eigen::Matrix4d& R = X_W[i + 1].matrix();
    for (int j = 0; j < 3; ++j) {
      for (int r = 0; r < 2; ++r) {
        R(r, j) = (P(r, 0) * X[0][j] + P(r, 1) * X[1][j]) + P(r, 2) * X[2][j];
      }
      R(2, j) = P(2, 0) * X[0][j] + (P(2, 1) * X[1][j] + P(2, 2) * X[2][j]);
    }
    for (int r = 0; r < 2; ++r) {
      R(r, 3) = ((P(r, 0) * t[0] + P(r, 1) * t[1]) + P(r, 2) * t[2]) + P(r, 3);
    }
    R(2, 3) = (P(2, 0) * t[0] + (P(2, 1) * t[1] + P(2, 2) * t[2])) + P(2, 3);
    R.row(3) << 0.0, 0.0, 0.0, 1.0;
  }
}

int TableGuard::geometryCount() const { return static_cast<int>(impl_->geoms.size()); }
const std::string& TableGuard::geometryName(int index) const { return impl_->geoms.at(index).name; }

TableDistance TableGuard::minDistance(const std::array<Eigen::Isometry3d, 8>& X_W,
                                      double exact_below_m) const {
  const Impl& m = *impl_;
  TableDistance best;
  best.distance_m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < static_cast<int>(m.geoms.size()); ++k) {
    const auto& g = m.geoms[k];
    const Eigen::Isometry3d& X_WL = X_W[g.link];
    const double bound = m.pointBox(X_WL * g.center_L) - g.bound_radius;
    if (bound >= best.distance_m) continue;  // cannot beat the best so far
    if (bound > exact_below_m) {
      best = TableDistance{bound, k, false};
      continue;
    }
    const double d = m.exact(g, X_WL);
    if (d < best.distance_m) best = TableDistance{d, k, true};
  }
  return best;
}

TableDistance TableGuard::checkClearance(const std::array<Eigen::Isometry3d, 8>& X_W,
                                         double clear_m) const {
  const Impl& m = *impl_;
  TableDistance low;
  low.distance_m = std::numeric_limits<double>::infinity();
  for (int k = 0; k < static_cast<int>(m.geoms.size()); ++k) {
    const auto& g = m.geoms[k];
    const Eigen::Isometry3d& X_WL = X_W[g.link];
    // minDistance's own test first: a sphere bound above clear_m passes there as here.
    double d = m.pointBox(X_WL * g.center_L) - g.bound_radius;
    bool exact = false;
    if (!(d > clear_m)) {
      const double box = m.boxBound(g, X_WL) - kExactSpare_m;
      if (box >= clear_m) {
        d = std::max(d, box);
      } else {
        d = m.exact(g, X_WL);
        exact = true;
        // Too close: minDistance decides and says which geometry and how far, as before.
        if (d < clear_m) return minDistance(X_W, clear_m);
      }
    }
    if (d < low.distance_m) low = TableDistance{d, k, exact};
  }
  return low;
}

double TableGuard::boxLowerBound_m(const std::array<Eigen::Isometry3d, 8>& X_W,
                                   int geometry) const {
  const auto& g = impl_->geoms.at(geometry);
  return impl_->boxBound(g, X_W[g.link]);
}

std::vector<double> TableGuard::allDistances(const std::array<Eigen::Isometry3d, 8>& X_W) const {
  std::vector<double> out;
  for (const auto& g : impl_->geoms) out.push_back(impl_->exact(g, X_W[g.link]));
  return out;
}

}  // namespace ttsim::arm
