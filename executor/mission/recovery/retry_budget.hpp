// A retry budget that no halt refills: the executor's retry loops (the route's recoveries, the
// way to the route start, the staging pose, the undock lane, docking attempts, the undock ->
// return-to-dock cycle) each spend one per retry, and only real progress (a goal reached, a
// stage completed) or the operator's reset refills it. A safety stop halts the behaviour tree
// and restarts every leaf; a counter kept in a leaf would start again at zero each time, so a
// robot that keeps tripping would retry for ever.
#pragma once

#include <limits>

namespace swath::nav {

class RetryBudget {
 public:
  // `limit` retries; `what` names the loop for the park reason (a static string).
  RetryBudget(int limit, const char* what) : limit_(limit < 0 ? 0 : limit), what_(what) {}
  // One more retry. False when the budget is exhausted: the caller parks the robot.
  bool spend() {
    if (used_ >= limit_) {
      exhausted_ = true;
      return false;
    }
    ++used_;
    return true;
  }
  // Real progress: the loop starts afresh.
  void refill() {
    used_ = 0;
    exhausted_ = false;
    best_to_go_m_ = kNoProgressYet;
  }
  // For a loop that drives towards one target: called with the distance still to go before
  // each spend. Nearer than ever before by more than `step_m` is progress and refills the
  // budget; the refills are bounded by the first distance over `step_m`, so the loop still
  // ends. A robot that fails, backs off and fails again in one place gains nothing.
  void progress(double to_go_m, double step_m) {
    if (!(to_go_m < best_to_go_m_ - step_m)) return;
    if (best_to_go_m_ != kNoProgressYet) used_ = 0;
    best_to_go_m_ = to_go_m;
  }
  bool exhausted() const { return exhausted_; }
  int used() const { return used_; }
  int limit() const { return limit_; }
  const char* what() const { return what_; }

 private:
  int limit_;
  const char* what_;
  static constexpr double kNoProgressYet = std::numeric_limits<double>::infinity();
  int used_ = 0;
  bool exhausted_ = false;
  double best_to_go_m_ = kNoProgressYet;
};

}  // namespace swath::nav
