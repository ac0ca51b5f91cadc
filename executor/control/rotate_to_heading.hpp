// Rotate-to-heading decisions for the Regulated Pure Pursuit controller: when to stop driving
// and turn in place towards the carrot (with hysteresis, so turning and driving do not
// alternate, Nav2 #5166), and how fast to turn so the turn stops on its target. Nothing here
// allocates or throws.
#pragma once

namespace swath::nav {

// Turns in place once the carrot lies more than start_angle_rad off the heading, and keeps
// turning until it lies less than stop_angle_rad off (stop < start).
class RotateToHeading {
 public:
  RotateToHeading(double start_angle_rad, double stop_angle_rad)
      : start_angle_rad_(start_angle_rad), stop_angle_rad_(stop_angle_rad) {}
  // Updates the decision for the carrot at carrot_angle_rad (robot frame, left positive) and
  // returns whether to turn in place.
  bool update(double carrot_angle_rad);
  bool active() const { return active_; }
  void reset() { active_ = false; }

 private:
  double start_angle_rad_;
  double stop_angle_rad_;
  bool active_ = false;
};

// The turning rate (signed like angle_error_rad) towards a heading angle_error_rad away: at
// most max_rate_radps, and no faster than still stops on the target when held for one cycle
// of dt_s and then braked at accel_radps2.
double turn_rate_to(double angle_error_rad, double max_rate_radps, double accel_radps2, double dt_s);

}  // namespace swath::nav
