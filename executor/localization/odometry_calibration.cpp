#include "executor/localization/odometry_calibration.hpp"

#include <algorithm>
#include <cmath>

namespace swath::loc {
namespace {

// Priors that keep the fits defined before both kinds of window have been seen: k = 1 worth one
// 1 rad turn, drift = 0 and k_dist = 1 worth one 5 m window.
constexpr double kPriorTurn_rad2 = 1.0;
constexpr double kPriorDistance_m2 = 25.0;

// The error fraction the residuals leave: `sigmas` RMS residuals, never below the floor. Before
// the fit has its windows, the uncalibrated default unless windows it could not explain show
// more: an odometry the calibration cannot fit is at least as wrong as those windows say.
double rms_fraction(double res2, double weight, double fallback, double floor, double sigmas,
                    int min_windows) {
  const double measured = weight > 0.0 ? sigmas * std::sqrt(res2 / weight) : 0.0;
  if (weight < min_windows - 0.5) return std::max(fallback, measured);
  return std::max(floor, measured);
}

}  // namespace

void OdometryCalibration::on_odometry(double ds_m, double dtheta_rad, double w_radps) {
  w_radps_ = w_radps;
  if (heading_anchor_) {
    win_theta_rad_ += dtheta_rad;
    win_s_m_ += ds_m;
  }
  if (distance_anchor_) {
    // Straight: the net turn small (the chord is then the path to 1e-5), and no S-bend that
    // would make the path longer than its chord (the controller's own wiggle is ~0.005 rad/s).
    dwin_s_m_ += std::abs(ds_m);
    dwin_turn_rad_ += dtheta_rad;
    dwin_abs_turn_rad_ += std::abs(dtheta_rad);
    if (std::abs(dwin_turn_rad_) > c_.max_straight_turn_rad ||
        dwin_abs_turn_rad_ > 10.0 * c_.max_straight_turn_rad) {
      distance_anchor_ = false;
    }
  }
}

void OdometryCalibration::on_heading(double yaw_rad, double sigma_rad) {
  // Mid-turn the yaw's epoch and the odometry's instant differ by the rate times the latency.
  if (std::abs(w_radps_) > c_.quiet_rate_radps) return;
  if (heading_anchor_ && (std::abs(win_theta_rad_) >= c_.min_turn_window_rad ||
                          std::abs(win_s_m_) >= c_.min_heading_window_m)) {
    close_heading_window(win_theta_rad_ + wrap_angle_rad(yaw_rad - anchor_yaw_rad_ - win_theta_rad_),
                         anchor_yaw_var_ + sigma_rad * sigma_rad);
  } else if (heading_anchor_) {
    return;  // keep filling this window
  }
  heading_anchor_ = true;
  anchor_yaw_rad_ = yaw_rad;
  anchor_yaw_var_ = sigma_rad * sigma_rad;
  win_theta_rad_ = win_s_m_ = 0.0;
}

void OdometryCalibration::close_heading_window(double dpsi_rad, double noise_var_rad2) {
  const double th = win_theta_rad_, s = win_s_m_;
  const bool turn = std::abs(th) >= c_.min_turn_window_rad;
  // A window no calibration within max_correction explains stays out of the fit (one bad yaw
  // would bend it), but not out of the error model: it is an error the odometry showed.
  const bool unexplained = turn ? std::abs((dpsi_rad - drift_ * s) / th - 1.0) > c_.max_correction
                                : std::abs(dpsi_rad - th) > c_.max_drift_rad_per_m * std::abs(s);
  if (heading_calibrated() || unexplained) {
    // Out of sample, less what the two yaws' own noise explains.
    const double r = dpsi_rad - (k_turn_ * th + drift_ * s);
    const double e2 = std::max(0.0, r * r - noise_var_rad2);
    if (turn) {
      turn_res2_ = c_.forgetting * turn_res2_ + e2 / (th * th);
      turn_res_w_ = c_.forgetting * turn_res_w_ + 1.0;
    } else {
      drift_res2_ = c_.forgetting * drift_res2_ + e2 / (s * s);
      drift_res_w_ = c_.forgetting * drift_res_w_ + 1.0;
    }
  }
  if (unexplained) return;
  const double l = c_.forgetting;
  a11_ = l * a11_ + th * th;
  a12_ = l * a12_ + th * s;
  a22_ = l * a22_ + s * s;
  b1_ = l * b1_ + th * dpsi_rad;
  b2_ = l * b2_ + s * dpsi_rad;
  ++heading_windows_;
  const double m11 = a11_ + kPriorTurn_rad2, m22 = a22_ + kPriorDistance_m2, m12 = a12_;
  const double r1 = b1_ + kPriorTurn_rad2, r2 = b2_;
  const double det = m11 * m22 - m12 * m12;
  if (!(det > 0.0)) return;
  k_turn_ = std::clamp((r1 * m22 - m12 * r2) / det, 1.0 - c_.max_correction, 1.0 + c_.max_correction);
  drift_ = (m11 * r2 - m12 * r1) / det;
}

void OdometryCalibration::on_position(const Point2& antenna_m, double sigma_m) {
  if (distance_anchor_ && dwin_s_m_ >= c_.min_distance_window_m) {
    const double chord = distance(antenna_m, anchor_p_), s = dwin_s_m_;
    // Out of the fit when no calibration within max_correction explains it, but into the
    // error model (as for the heading windows). Along the chord each end's noise counts once.
    const bool unexplained = std::abs(chord / s - 1.0) > c_.max_correction;
    if (distance_calibrated() || unexplained) {
      const double r = chord - k_dist_ * s;
      dist_res2_ = c_.forgetting * dist_res2_ + std::max(0.0, r * r - anchor_p_var_ - sigma_m * sigma_m) / (s * s);
      dist_res_w_ = c_.forgetting * dist_res_w_ + 1.0;
    }
    if (!unexplained) {
      d11_ = c_.forgetting * d11_ + s * s;
      db_ = c_.forgetting * db_ + s * chord;
      ++distance_windows_;
      k_dist_ = (db_ + kPriorDistance_m2) / (d11_ + kPriorDistance_m2);
    }
    distance_anchor_ = false;
  }
  if (!distance_anchor_) {
    distance_anchor_ = true;
    anchor_p_ = antenna_m;
    anchor_p_var_ = sigma_m * sigma_m;
    dwin_s_m_ = dwin_turn_rad_ = dwin_abs_turn_rad_ = 0.0;
  }
}

double OdometryCalibration::turn_error() const {
  return rms_fraction(turn_res2_, turn_res_w_, c_.turn_error, c_.floor_turn_error,
                      c_.residual_sigmas, c_.min_windows);
}

double OdometryCalibration::yaw_drift_error_rad_per_m() const {
  return rms_fraction(drift_res2_, drift_res_w_, c_.yaw_drift_rad_per_m,
                      c_.floor_yaw_drift_rad_per_m, c_.residual_sigmas, c_.min_windows);
}

double OdometryCalibration::scale_error() const {
  return rms_fraction(dist_res2_, dist_res_w_, c_.scale_error, c_.floor_scale_error,
                      c_.residual_sigmas, c_.min_windows);
}

}  // namespace swath::loc
