// The paper's 12-state EKF (Sect. 3.3, Eqs. 4-9): state, constant-velocity prediction with the
// Jacobian covariance step, and gated measurement updates. Fixed-size Eigen only: nothing here
// allocates or throws. Policy (which sensor, which R, when) lives in Localizer.
#pragma once

#include <Eigen/Core>

namespace swath::loc {

// Eq. 4: xi = [x y z roll pitch yaw vx vy vz wx wy wz]; position and Euler angles in the local
// ENU frame, velocities in the body frame (x forward, y left, z up).
enum StateIndex : int { kX = 0, kY, kZ, kRoll, kPitch, kYaw, kVx, kVy, kVz, kWx, kWy, kWz };
constexpr int kStateDim = 12;

using StateVec = Eigen::Matrix<double, kStateDim, 1>;
using StateCov = Eigen::Matrix<double, kStateDim, kStateDim>;

struct EkfConfig {
  // Table 1, variance rates per second (P += dt * Q, Eq. 7). Q_rpy = 0.03 is the table's one
  // value for orientation and is used for roll, pitch and yaw alike.
  StateVec q_rate = (StateVec() << 0.05, 0.05, 0.05,     // Q_p
                     0.03, 0.03, 0.03,                   // Q_rpy
                     0.025, 0.025, 0.04,                 // Q_v
                     0.01, 0.01, 0.02).finished();       // Q_omega
  // Longest step of one Jacobian linearisation; longer predictions are split.
  double max_step_s = 0.05;
};

struct UpdateResult {
  bool accepted = false;
  double d2 = 0.0;  // squared Mahalanobis distance of the innovation (Eq. 9)
};

class Ekf {
 public:
  explicit Ekf(const EkfConfig& config = {});

  void set_state(const StateVec& x, const StateCov& p);
  const StateVec& state() const { return x_; }
  const StateCov& covariance() const { return p_; }

  // Eqs. 5-7 over dt_s (split into steps of at most max_step_s).
  void predict(double dt_s);

  // GNSS antenna position (x, y) in ENU. The antenna sits at lever_body (x forward, y left)
  // from the reference point; the model is p + Rz(yaw) * lever. Yaw is a consider state here
  // (Schmidt): its uncertainty enters S through the lever arm, but the update never moves yaw.
  // With Table 1's Q_yaw the prior yaw sigma reaches degrees between heading fixes, and a full
  // update would explain 1.5 cm antenna noise as rotation about a 0.3 m lever (degrees of yaw
  // noise, a random walk while standing). Roll and pitch are never observed (flat sites), so
  // the antenna height does not enter.
  // gate_cov, when given, replaces S in the gate test only (see Localizer's rejection streak).
  UpdateResult update_position(const Eigen::Vector2d& z_enu_m, const Eigen::Matrix2d& r,
                               const Eigen::Vector2d& lever_body_m, double gate,
                               const Eigen::Matrix2d* gate_cov = nullptr);
  // Innovation covariance S of a position measurement right now (for gating bookkeeping).
  Eigen::Matrix2d position_innovation_cov(const Eigen::Matrix2d& r,
                                          const Eigen::Vector2d& lever_body_m) const;
  // Yaw (ENU, rad) with variance r_rad2; the innovation is wrapped.
  UpdateResult update_yaw(double z_yaw_rad, double r_rad2, double gate);
  // Wheel odometry in differential mode: forward speed and yaw rate (body frame). gate_cov, when
  // given, replaces S in the gate test only.
  UpdateResult update_twist(double v_mps, double w_radps, const Eigen::Matrix2d& r, double gate,
                            const Eigen::Matrix2d* gate_cov = nullptr);
  // The differential drive's constraint: no sideways body velocity, with variance r (slip).
  UpdateResult update_no_side_slip(double r_mps2);

  // Transition Jacobian at the current state for a step dt_s (exposed for tests).
  StateCov jacobian(double dt_s) const;
  static StateVec transition(const StateVec& x, double dt_s);

 private:
  template <int M>
  UpdateResult update(const Eigen::Matrix<double, M, 1>& nu,
                      const Eigen::Matrix<double, M, kStateDim>& h,
                      const Eigen::Matrix<double, M, M>& r, double gate,
                      const Eigen::Matrix<double, M, M>* gate_cov, int consider_index);
  void wrap_angles();

  EkfConfig config_;
  StateVec x_ = StateVec::Zero();
  StateCov p_ = StateCov::Identity();
};

}  // namespace swath::loc
