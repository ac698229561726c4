#include "plugins/estimation/ball_ekf.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ttsim::estimation {

BallDynamics::BallDynamics(const proto::BallEstimatorConfig& config) : c_(config) {}

Vector6d BallDynamics::step(const Vector6d& x, double h) const {
  const double k = c_.drag_k_per_m();
  auto f = [&](const Vector6d& s) {
    Vector6d d;
    const Eigen::Vector3d v = s.tail<3>();
    d.head<3>() = v;
    if (k == 0.0 && v.allFinite()) {
      // (0, 0, −g) − 0·‖v‖·v is exactly (0, 0, −g) for finite v (0 − ±0 = +0): skip the norm.
      d.tail<3>() = Eigen::Vector3d(0, 0, -c_.gravity_mps2());
    } else {
      d.tail<3>() = Eigen::Vector3d(0, 0, -c_.gravity_mps2()) - k * v.norm() * v;
    }
    return d;
  };
  const Vector6d k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// A step that ends below the table top over the table, moving down, is redone as: fly to the
// contact (linear estimate of the fraction), bounce, fly the rest.
Vector6d BallDynamics::bounceIfNeeded(const Vector6d& before, const Vector6d& after, double h) const {
  const double z_c = c_.table_z_top_m() + c_.ball_radius_m();
  const bool over = std::abs(after[0]) <= c_.table_half_width_m() && after[1] <= c_.table_y_near_m() &&
                    after[1] >= c_.table_y_far_m();
  if (!(over && before[2] >= z_c && after[2] < z_c && after[5] < 0.0)) return after;
  double s = h * (before[2] - z_c) / (before[2] - after[2]);
  for (int it = 0; it < 3; ++it) {
    const Vector6d m = step(before, s);
    s -= (m[2] - z_c) / m[5];
    s = std::clamp(s, 0.0, h);
  }
  Vector6d c = step(before, s);
  c[2] = z_c;
  c[3] *= c_.table_tangential();
  c[4] *= c_.table_tangential();
  c[5] = -c_.table_restitution() * c[5];
  return step(c, h - s);
}

Vector6d BallDynamics::propagate(const Vector6d& x, double dt) const {
  if (!(dt > 0.0)) return x;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / c_.step_s())));
  const double h = dt / n;
  Vector6d s = x;
  for (int i = 0; i < n; ++i) s = bounceIfNeeded(s, step(s, h), h);
  return s;
}

bool BallDynamics::propagateToPlaneDragFree(Vector6d& x, double y_plane, double max_time,
                                            double& t) const {
  const double g = c_.gravity_mps2();
  const double z_c = c_.table_z_top_m() + c_.ball_radius_m();
  const double z_fall = c_.table_z_top_m() - 1.0;
  // The later root of z + v_z τ − ½ g τ² = level (descending through it); +inf if never.
  auto descend = [g](double z, double vz, double level) {
    const double disc = vz * vz + 2.0 * g * (z - level);
    if (!(disc >= 0.0)) return std::numeric_limits<double>::infinity();
    return (vz + std::sqrt(disc)) / g;
  };
  t = 0.0;
  if (x[1] >= y_plane) return false;
  for (int bounce = 0; bounce <= 16; ++bounce) {
    const Eigen::Vector3d p = x.head<3>(), v = x.tail<3>();
    if (!(v.y() > 0.0)) return false;   // y is linear: it never gets there
    const double to_plane = (y_plane - p.y()) / v.y();
    double to_table = std::numeric_limits<double>::infinity();
    if (p.z() >= z_c) {
      const double tc = descend(p.z(), v.z(), z_c);
      const double xc = p.x() + v.x() * tc, yc = p.y() + v.y() * tc;
      if (std::abs(xc) <= c_.table_half_width_m() && yc <= c_.table_y_near_m() &&
          yc >= c_.table_y_far_m()) {
        to_table = tc;
      }
    }
    const double tau = std::min(to_plane, to_table);
    if (descend(p.z(), v.z(), z_fall) < tau || t + tau > max_time) return false;
    x.head<3>() = p + v * tau;
    x[2] -= 0.5 * g * tau * tau;
    x[5] = v.z() - g * tau;
    t += tau;
    if (to_plane <= to_table) {
      x[1] = y_plane;
      return true;
    }
    x[2] = z_c;
    x[3] *= c_.table_tangential();
    x[4] *= c_.table_tangential();
    x[5] = -c_.table_restitution() * x[5];
  }
  return false;   // still bouncing: the ball rolls on the table
}

bool BallDynamics::propagateToPlane(Vector6d& x, double y_plane, double max_time, double& t) const {
  if (c_.drag_k_per_m() == 0.0) return propagateToPlaneDragFree(x, y_plane, max_time, t);
  t = 0.0;
  const double h = c_.predict_step_s();
  if (x[1] >= y_plane) return false;
  while (t < max_time) {
    const Vector6d next = bounceIfNeeded(x, step(x, h), h);
    if (next[2] < c_.table_z_top_m() - 1.0) return false;   // fell far below the table
    if (next[1] >= y_plane) {
      // Secant on the step length (the bounce never happens this close to the plane's y
      // inside the same step in practice; if it did, the fraction is still consistent).
      double s = h * (y_plane - x[1]) / (next[1] - x[1]);
      for (int it = 0; it < 3; ++it) {
        const Vector6d m = bounceIfNeeded(x, step(x, s), s);
        s -= (m[1] - y_plane) / m[4];
        s = std::clamp(s, 0.0, h);
      }
      x = bounceIfNeeded(x, step(x, s), s);
      t += s;
      return true;
    }
    x = next;
    t += h;
  }
  return false;
}

BallEkf::BallEkf(const proto::BallEstimatorConfig& config) : dyn_(config) {
  if (!(config.meas_sigma_m() > 0) || !(config.accel_psd() > 0) || !(config.gate_chi2() > 0) ||
      !(config.step_s() > 0) || !(config.predict_step_s() > 0) || config.init_frames() < 2) {
    throw std::invalid_argument(
        "BallEstimatorConfig: expected meas_sigma_m, accel_psd, gate_chi2, step_s, predict_step_s > 0 "
        "and init_frames >= 2");
  }
}

void BallEkf::reset() {
  est_ = BallEstimate{};
  init_.clear();
  consecutive_rejects_ = 0;
}

void BallEkf::predictInPlace(BallEstimate& e, double t_s) const {
  const double dt = t_s - e.t_s;
  if (!(dt > 0.0)) return;
  // F by central differences of the full propagation (bounce included).
  Matrix6d F;
  const double h = 1e-4;
  for (int k = 0; k < 6; ++k) {
    Vector6d dp = e.x, dm = e.x;
    dp[k] += h;
    dm[k] -= h;
    F.col(k) = (dyn_.propagate(dp, dt) - dyn_.propagate(dm, dt)) / (2.0 * h);
  }
  const double q = dyn_.config().accel_psd();
  Matrix6d Q = Matrix6d::Zero();
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Q.topLeftCorner<3, 3>() = q * dt * dt * dt / 3.0 * I;
  Q.topRightCorner<3, 3>() = q * dt * dt / 2.0 * I;
  Q.bottomLeftCorner<3, 3>() = q * dt * dt / 2.0 * I;
  Q.bottomRightCorner<3, 3>() = q * dt * I;
  e.x = dyn_.propagate(e.x, dt);
  e.P = F * e.P * F.transpose() + Q;
  e.t_s = t_s;
}

BallEstimate BallEkf::predictTo(double t_s) const {
  BallEstimate e = est_;
  if (e.valid) predictInPlace(e, t_s);
  return e;
}

// Least-squares fit of p(t) = p0 + v0 τ + ½ g τ² (τ = t − t_last) to the gathered frames:
// the prior of a new ball (traj-gen estimate_flight_params.m fits a 2nd-order polynomial).
bool BallEkf::initialise() {
  const auto& c = dyn_.config();
  const std::size_t n = init_.size();
  const double t_last = init_.back().first;
  Eigen::MatrixXd A(n, 2);
  Eigen::MatrixXd b(n, 3);
  for (std::size_t i = 0; i < n; ++i) {
    const double tau = init_[i].first - t_last;
    A(i, 0) = 1.0;
    A(i, 1) = tau;
    Eigen::Vector3d p = init_[i].second;
    p.z() += 0.5 * c.gravity_mps2() * tau * tau;
    b.row(i) = p.transpose();
  }
  const Eigen::Matrix2d AtA = A.transpose() * A;
  if (std::abs(AtA.determinant()) < 1e-12) return false;
  const Eigen::MatrixXd sol = AtA.ldlt().solve(A.transpose() * b);   // 2 × 3
  // Reject an initialisation that contains an outlier: residuals beyond 4 σ.
  const Eigen::MatrixXd res = A * sol - b;
  if (res.rowwise().norm().maxCoeff() > 4.0 * c.meas_sigma_m() * std::sqrt(3.0)) return false;
  est_.valid = true;
  est_.t_s = t_last;
  est_.x.head<3>() = sol.row(0).transpose();
  est_.x.tail<3>() = sol.row(1).transpose();
  // Covariance of the least-squares fit, σ² (AᵀA)⁻¹ per axis.
  const Eigen::Matrix2d C = c.meas_sigma_m() * c.meas_sigma_m() * AtA.inverse();
  est_.P.setZero();
  for (int k = 0; k < 3; ++k) {
    est_.P(k, k) = C(0, 0);
    est_.P(k, k + 3) = est_.P(k + 3, k) = C(0, 1);
    est_.P(k + 3, k + 3) = C(1, 1);
  }
  init_.clear();
  return true;
}

BallEkf::Result BallEkf::update(const proto::CameraFrame& frame) {
  if (!frame.valid()) return Result::kInvalidFrame;
  const auto& c = dyn_.config();
  const double t = frame.t_s();
  const Eigen::Vector3d z(frame.px(), frame.py(), frame.pz());
  // A long gap means a new ball.
  bool was_reset = false;
  if (t - t_last_seen_ > c.reset_after_s() && (est_.valid || !init_.empty())) {
    reset();
    ++resets_;
    was_reset = true;
  }
  if (!est_.valid) {
    if (!init_.empty() && t - init_.back().first > c.reset_after_s()) init_.clear();
    init_.emplace_back(t, z);
    t_last_seen_ = t;
    if (init_.size() >= c.init_frames()) {
      if (initialise()) {
        ++accepted_;
        return was_reset ? Result::kReset : Result::kAccepted;
      }
      init_.erase(init_.begin());   // slide the window past a bad frame
    }
    return was_reset ? Result::kReset : Result::kInitialising;
  }
  BallEstimate pred = est_;
  predictInPlace(pred, t);
  const Eigen::Vector3d nu = z - pred.x.head<3>();
  const Eigen::Matrix3d R = c.meas_sigma_m() * c.meas_sigma_m() * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d S = pred.P.topLeftCorner<3, 3>() + R;
  const Eigen::LDLT<Eigen::Matrix3d> S_ldlt(S);
  const double d2 = nu.dot(S_ldlt.solve(nu));
  if (!(d2 <= c.gate_chi2())) {
    ++rejected_;
    if (++consecutive_rejects_ >= c.max_consecutive_outliers()) {
      // The filter has lost the ball (or it is a new one): start again from this frame.
      reset();
      ++resets_;
      init_.emplace_back(t, z);
      t_last_seen_ = t;
      return Result::kReset;
    }
    return Result::kRejected;
  }
  consecutive_rejects_ = 0;
  // K = P Hᵀ S⁻¹ with H = [I 0]; Joseph form keeps P symmetric positive definite.
  const Eigen::Matrix<double, 6, 3> PHt = pred.P.leftCols<3>();
  const Eigen::Matrix<double, 6, 3> K = S_ldlt.solve(PHt.transpose()).transpose();
  Eigen::Matrix<double, 6, 6> IKH = Matrix6d::Identity();
  IKH.leftCols<3>() -= K;
  pred.x += K * nu;
  pred.P = IKH * pred.P * IKH.transpose() + K * R * K.transpose();
  est_ = pred;
  t_last_seen_ = t;
  ++accepted_;
  return was_reset ? Result::kReset : Result::kAccepted;
}

HitPrediction predictHit(const BallDynamics& dyn, const BallEstimate& e) {
  HitPrediction out;
  if (!e.valid) return out;
  const double plane = dyn.config().hit_plane_y_m();
  auto run = [&](const Vector6d& x0, Eigen::Matrix<double, 7, 1>& y) {
    Vector6d x = x0;
    double t = 0.0;
    if (!dyn.propagateToPlane(x, plane, 2.0, t)) return false;
    y.head<6>() = x;
    y[6] = t;
    return true;
  };
  Eigen::Matrix<double, 7, 1> mean;
  if (!run(e.x, mean)) return out;
  // Unscented transform, α = 1, κ = 0: 12 points x ± sqrt(n P) columns, equal weights.
  const int n = 6;
  const Eigen::LLT<Matrix6d> llt(n * e.P);
  if (llt.info() == Eigen::Success) {
    const Matrix6d L = llt.matrixL();
    std::vector<Eigen::Matrix<double, 7, 1>> ys;
    for (int k = 0; k < n; ++k) {
      for (double sgn : {1.0, -1.0}) {
        Eigen::Matrix<double, 7, 1> y;
        if (run(e.x + sgn * L.col(k), y)) ys.push_back(y);
      }
    }
    if (ys.size() == static_cast<std::size_t>(2 * n)) {
      Eigen::Matrix<double, 7, 1> m = Eigen::Matrix<double, 7, 1>::Zero();
      for (const auto& y : ys) m += y / (2.0 * n);
      for (const auto& y : ys) out.cov += (y - m) * (y - m).transpose() / (2.0 * n);
    }
  }
  out.valid = true;
  out.p_W = mean.head<3>();
  out.v_W = mean.segment<3>(3);
  out.t_s = e.t_s + mean[6];
  return out;
}

}  // namespace ttsim::estimation
