#include "executor/localization/ekf.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "formats/geo/geometry.hpp"

namespace swath::loc {
namespace {

struct Trig {
  double sr, cr, sp, cp, sy, cy;
  explicit Trig(const StateVec& x)
      : sr(std::sin(x[kRoll])), cr(std::cos(x[kRoll])), sp(std::sin(x[kPitch])),
        cp(std::cos(x[kPitch])), sy(std::sin(x[kYaw])), cy(std::cos(x[kYaw])) {}
};

// C = Rz(yaw) Ry(pitch) Rx(roll): body -> ENU.
Eigen::Matrix3d rotation(const Trig& t) {
  Eigen::Matrix3d c;
  c << t.cy * t.cp, t.cy * t.sp * t.sr - t.sy * t.cr, t.cy * t.sp * t.cr + t.sy * t.sr,
      t.sy * t.cp, t.sy * t.sp * t.sr + t.cy * t.cr, t.sy * t.sp * t.cr - t.cy * t.sr,
      -t.sp, t.cp * t.sr, t.cp * t.cr;
  return c;
}

// T(roll, pitch): body angular velocity -> Euler angle rates.
Eigen::Matrix3d euler_rate_map(const Trig& t) {
  const double tp = t.sp / t.cp;
  Eigen::Matrix3d m;
  m << 1.0, t.sr * tp, t.cr * tp,
      0.0, t.cr, -t.sr,
      0.0, t.sr / t.cp, t.cr / t.cp;
  return m;
}

// Antenna position p + Rz(yaw) * lever and its Jacobian.
void position_model(const StateVec& x, const Eigen::Vector2d& lever, Eigen::Vector2d& predicted,
                    Eigen::Matrix<double, 2, kStateDim>& h) {
  const double sy = std::sin(x[kYaw]), cy = std::cos(x[kYaw]);
  predicted << x[kX] + cy * lever.x() - sy * lever.y(), x[kY] + sy * lever.x() + cy * lever.y();
  h.setZero();
  h(0, kX) = 1.0;
  h(1, kY) = 1.0;
  h(0, kYaw) = -sy * lever.x() - cy * lever.y();
  h(1, kYaw) = cy * lever.x() - sy * lever.y();
}

}  // namespace

Ekf::Ekf(const EkfConfig& config) : config_(config) {}

void Ekf::set_state(const StateVec& x, const StateCov& p) {
  x_ = x;
  p_ = 0.5 * (p + p.transpose());
  wrap_angles();
}

StateVec Ekf::transition(const StateVec& x, double dt_s) {
  const Trig t(x);
  StateVec out = x;
  out.segment<3>(kX) += rotation(t) * x.segment<3>(kVx) * dt_s;
  out.segment<3>(kRoll) += euler_rate_map(t) * x.segment<3>(kWx) * dt_s;
  return out;
}

StateCov Ekf::jacobian(double dt_s) const {
  const Trig t(x_);
  const Eigen::Vector3d v = x_.segment<3>(kVx);
  const Eigen::Vector3d w = x_.segment<3>(kWx);
  StateCov f = StateCov::Identity();

  Eigen::Matrix3d dc_droll, dc_dpitch, dc_dyaw;
  dc_droll << 0.0, t.cy * t.sp * t.cr + t.sy * t.sr, -t.cy * t.sp * t.sr + t.sy * t.cr,
      0.0, t.sy * t.sp * t.cr - t.cy * t.sr, -t.sy * t.sp * t.sr - t.cy * t.cr,
      0.0, t.cp * t.cr, -t.cp * t.sr;
  dc_dpitch << -t.cy * t.sp, t.cy * t.cp * t.sr, t.cy * t.cp * t.cr,
      -t.sy * t.sp, t.sy * t.cp * t.sr, t.sy * t.cp * t.cr,
      -t.cp, -t.sp * t.sr, -t.sp * t.cr;
  dc_dyaw << -t.sy * t.cp, -t.sy * t.sp * t.sr - t.cy * t.cr, -t.sy * t.sp * t.cr + t.cy * t.sr,
      t.cy * t.cp, t.cy * t.sp * t.sr - t.sy * t.cr, t.cy * t.sp * t.cr + t.sy * t.sr,
      0.0, 0.0, 0.0;
  f.block<3, 1>(kX, kRoll) = dc_droll * v * dt_s;
  f.block<3, 1>(kX, kPitch) = dc_dpitch * v * dt_s;
  f.block<3, 1>(kX, kYaw) = dc_dyaw * v * dt_s;
  f.block<3, 3>(kX, kVx) = rotation(t) * dt_s;

  const double tp = t.sp / t.cp;
  const double sec2 = 1.0 / (t.cp * t.cp);
  const double a = t.sr * w[1] + t.cr * w[2];  // sin(r) wy + cos(r) wz
  const double b = t.cr * w[1] - t.sr * w[2];  // d a / d roll
  f(kRoll, kRoll) += b * tp * dt_s;
  f(kRoll, kPitch) += a * sec2 * dt_s;
  f(kPitch, kRoll) += -a * dt_s;
  f(kYaw, kRoll) += b / t.cp * dt_s;
  f(kYaw, kPitch) += a * t.sp * sec2 * dt_s;
  f.block<3, 3>(kRoll, kWx) = euler_rate_map(t) * dt_s;
  return f;
}

void Ekf::predict(double dt_s) {
  while (dt_s > 0.0) {
    const double step = dt_s > config_.max_step_s ? config_.max_step_s : dt_s;
    const StateCov f = jacobian(step);
    x_ = transition(x_, step);
    p_ = f * p_ * f.transpose();
    p_.diagonal() += config_.q_rate * step;
    wrap_angles();
    dt_s -= step;
  }
}

template <int M>
UpdateResult Ekf::update(const Eigen::Matrix<double, M, 1>& nu,
                         const Eigen::Matrix<double, M, kStateDim>& h,
                         const Eigen::Matrix<double, M, M>& r, double gate,
                         const Eigen::Matrix<double, M, M>* gate_cov, int consider_index) {
  const Eigen::Matrix<double, kStateDim, M> pht = p_ * h.transpose();
  const Eigen::Matrix<double, M, M> s = h * pht + r;
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(s);
  UpdateResult res;
  if (llt.info() != Eigen::Success || !nu.allFinite()) return res;
  if (gate_cov != nullptr) {
    const Eigen::LLT<Eigen::Matrix<double, M, M>> gate_llt(*gate_cov);
    if (gate_llt.info() != Eigen::Success) return res;
    res.d2 = nu.dot(gate_llt.solve(nu));
  } else {
    res.d2 = nu.dot(llt.solve(nu));
  }
  if (!(res.d2 < gate * gate)) return res;  // Eq. 9: accept only d^2 < tau^2
  Eigen::Matrix<double, kStateDim, M> k = llt.solve(pht.transpose()).transpose();
  if (consider_index >= 0) k.row(consider_index).setZero();
  x_ += k * nu;
  // Joseph form: valid for any gain (so also the consider gain), and stays symmetric positive
  // definite whatever the rounding.
  const StateCov ikh = StateCov::Identity() - k * h;
  p_ = ikh * p_ * ikh.transpose() + k * r * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
  wrap_angles();
  res.accepted = true;
  return res;
}

Eigen::Matrix2d Ekf::position_innovation_cov(const Eigen::Matrix2d& r,
                                             const Eigen::Vector2d& lever_body_m) const {
  Eigen::Vector2d predicted;
  Eigen::Matrix<double, 2, kStateDim> h;
  position_model(x_, lever_body_m, predicted, h);
  return h * p_ * h.transpose() + r;
}

UpdateResult Ekf::update_position(const Eigen::Vector2d& z_enu_m, const Eigen::Matrix2d& r,
                                  const Eigen::Vector2d& lever_body_m, double gate,
                                  const Eigen::Matrix2d* gate_cov) {
  Eigen::Vector2d predicted;
  Eigen::Matrix<double, 2, kStateDim> h;
  position_model(x_, lever_body_m, predicted, h);
  return update<2>(Eigen::Vector2d(z_enu_m - predicted), h, r, gate, gate_cov, kYaw);
}

UpdateResult Ekf::update_yaw(double z_yaw_rad, double r_rad2, double gate) {
  Eigen::Matrix<double, 1, 1> nu(wrap_angle_rad(z_yaw_rad - x_[kYaw]));
  Eigen::Matrix<double, 1, kStateDim> h = Eigen::Matrix<double, 1, kStateDim>::Zero();
  h(0, kYaw) = 1.0;
  const Eigen::Matrix<double, 1, 1> r(r_rad2);
  return update<1>(nu, h, r, gate, nullptr, -1);
}

UpdateResult Ekf::update_twist(double v_mps, double w_radps, const Eigen::Matrix2d& r,
                               double gate, const Eigen::Matrix2d* gate_cov) {
  Eigen::Matrix<double, 2, kStateDim> h = Eigen::Matrix<double, 2, kStateDim>::Zero();
  h(0, kVx) = 1.0;
  h(1, kWz) = 1.0;
  const Eigen::Vector2d nu(v_mps - x_[kVx], w_radps - x_[kWz]);
  return update<2>(nu, h, r, gate, gate_cov, -1);
}

UpdateResult Ekf::update_no_side_slip(double r_mps2) {
  Eigen::Matrix<double, 1, kStateDim> h = Eigen::Matrix<double, 1, kStateDim>::Zero();
  h(0, kVy) = 1.0;
  const Eigen::Matrix<double, 1, 1> nu(-x_[kVy]);
  const Eigen::Matrix<double, 1, 1> r(r_mps2);
  return update<1>(nu, h, r, std::numeric_limits<double>::infinity(), nullptr, -1);
}

void Ekf::wrap_angles() {
  x_[kRoll] = wrap_angle_rad(x_[kRoll]);
  x_[kYaw] = wrap_angle_rad(x_[kYaw]);
}

}  // namespace swath::loc
