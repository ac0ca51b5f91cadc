#include "executor/mission/goals/navigator.hpp"

#include <algorithm>
#include <cmath>

namespace swath::nav {

const char* to_string(NavStatus s) {
  switch (s) {
    case NavStatus::running: return "running";
    case NavStatus::route_complete: return "route_complete";
    case NavStatus::blocked: return "blocked";
    case NavStatus::no_progress: return "no_progress";
    case NavStatus::collision_ahead: return "collision_ahead";
  }
  return "?";
}

namespace {

// The paper checks goals against the local costmap; unknown and out-of-window count as free.
// A goal the robot centre cannot occupy in the static map (inside a known obstacle's
// footprint zone or outside the boundary) is treated as blocked as well.
class NavigatorGoalCost final : public GoalCostLookup {
 public:
  NavigatorGoalCost(const Costmap2D& local, const Costmap2D& global) : local_(local), global_(global) {}
  std::uint8_t goal_cost(Point2 p) const override {
    const std::uint8_t g = global_.cost_at(p);
    if (g != kCostUnknown && impassable(g)) return kCostLethal;
    const std::uint8_t l = local_.cost_at(p);
    return l == kCostUnknown ? kCostFree : l;
  }

 private:
  const Costmap2D& local_;
  const Costmap2D& global_;
};

constexpr int kMaxPathPoints = 4096;

}  // namespace

Navigator::Navigator(const GlobalCostmap& global, const LocalCostmap& local, GoalManager& goals,
                     const NavigatorParams& params)
    : global_(global), local_(local), goals_(goals), params_(params),
      planner_(local.costmap().width() * local.costmap().height(), params.planner),
      smoother_(kMaxPathPoints, params.smoother),
      controller_(params.controller, local.params().inflation),
      combined_(local.costmap().width(), local.costmap().height(), local.costmap().resolution_m(),
                local.costmap().origin(), kCostFree) {
  goal_points_.reserve(64);
  plan_.reserve(kMaxPathPoints);
  previous_plan_.reserve(kMaxPathPoints);
  truncated_.reserve(kMaxPathPoints);
  smoothed_.reserve(kMaxPathPoints);
}

void Navigator::reset(double t_s, const Pose2& robot) {
  last_plan_t_s_ = -1e9;
  last_plan_status_ = PlanStatus::ok;
  final_xy_reached_ = UINT32_MAX;
  plan_.clear();
  controller_.reset();
  goals_.reset_progress(t_s, robot);
}

bool Navigator::path_blocked() const {
  if (plan_.size() < 2) return true;
  const double step = combined_.resolution_m();
  for (std::size_t i = 0; i + 1 < plan_.size(); ++i) {
    const double len = distance(plan_[i], plan_[i + 1]);
    for (double u = (i == 0 ? step : 0.0); u <= len; u += step) {
      const Point2 q = plan_[i] + (len > 0.0 ? u / len : 0.0) * (plan_[i + 1] - plan_[i]);
      if (impassable(combined_.cost_at(q))) return true;
    }
  }
  return false;
}

PlanStatus Navigator::replan(const Pose2& robot) {
  goal_points_.clear();
  const int k = goals_.horizon_size();
  int real_goals = 0;
  for (int slot = 0; slot < k && goal_points_.size() < goal_points_.capacity(); ++slot) {
    const Point2 g = goals_.waypoint(goals_.horizon_goal(slot)).p;
    const Point2 from = goal_points_.empty() ? robot.position() : goal_points_.back();
    const double d = distance(from, g);
    const double reach = distance(robot.position(), g);
    if (reach > params_.max_goal_distance_m) {
      // Outside the planning window: head for the point on the way to it at the window's edge,
      // or the farthest one short of it the robot can stand on (the line may cross an obstacle).
      const Point2 dir = (1.0 / d) * (g - from);
      double room = std::max(0.0, params_.max_goal_distance_m - distance(robot.position(), from));
      while (room > 0.2 && impassable(combined_.cost_at(from + room * dir))) room -= 0.25;
      if (room > 0.2) goal_points_.push_back(from + room * dir);
      break;
    }
    goal_points_.push_back(g);
    ++real_goals;
  }
  int legs = 0;
  plan_.swap(previous_plan_);
  PlanStatus st = planner_.plan(combined_, robot.position(), goal_points_, plan_, &legs);
  if (st == PlanStatus::goal_impassable && legs < real_goals) {
    // The robot cannot stand on that goal: postpone it like a blocked goal and keep the legs
    // before it.
    goals_.postpone(legs);
  }
  final_in_plan_ = legs == real_goals && static_cast<std::size_t>(real_goals) == goals_.remaining() &&
                   real_goals == static_cast<int>(goal_points_.size());
  partial_plan_ = legs < static_cast<int>(goal_points_.size());
  if (legs == 0) {
    // No way to any goal: keep the previous path so the controller brakes along it to the
    // blockage instead of the robot being stopped dead; step() reports `blocked` once stopped.
    plan_.swap(previous_plan_);
    return st;
  }
  return PlanStatus::ok;
}

NavOutput Navigator::step(double t_s, const Pose2& robot, double v_now_mps) {
  NavOutput out;
  goals_.prune(t_s, robot);
  if (goals_.done()) {
    out.status = NavStatus::route_complete;
    controller_.reset();
    return out;
  }
  combined_.set_origin(local_.costmap().origin());
  combine(global_.costmap(), local_.costmap(), combined_);

  // Replan at the bounded rate, and at once when the current path became blocked (but a
  // failing search is not repeated faster than the rate).
  const bool due = t_s - last_plan_t_s_ >= params_.replan_period_s;
  if (due || (last_plan_status_ == PlanStatus::ok && path_blocked())) {
    const NavigatorGoalCost cost(local_.costmap(), global_.costmap());
    goals_.defer_blocked(t_s, cost);
    if (goals_.done()) {
      out.status = NavStatus::route_complete;
      controller_.reset();
      return out;
    }
    last_plan_status_ = replan(robot);
    last_plan_t_s_ = t_s;
    out.replanned = true;
  }
  out.plan = last_plan_status_;
  if (plan_.size() < 2) {
    out.status = NavStatus::blocked;
    controller_.reset();
    return out;
  }

  if (!goals_.making_progress(t_s, robot)) {
    out.status = NavStatus::no_progress;
    controller_.reset();
    return out;
  }

  ControlCommand cmd;
  const std::uint32_t front_index = goals_.horizon_goal(0);
  const Waypoint& front = goals_.waypoint(front_index);
  if (goals_.remaining() == 1 &&
      (final_xy_reached_ == front_index || distance(front.p, robot.position()) <= goals_.params().goal_tolerance_m)) {
    // Within the final goal's position tolerance: only the heading is left. Latched, so the
    // robot does not drive back and forth around the goal (#3081) if turning moves it a bit.
    final_xy_reached_ = front_index;
    cmd = controller_.rotate_to(t_s, robot, front.yaw_rad);
  } else {
    truncate_ahead(plan_, robot.position(), params_.truncate_ahead_m, truncated_);
    resample(truncated_, params_.resample_spacing_m, smoothed_);
    smoother_.smooth(smoothed_, combined_);
    const PathToFollow follow{smoothed_, final_in_plan_, partial_plan_ || last_plan_status_ != PlanStatus::ok};
    cmd = controller_.compute(t_s, robot, v_now_mps, follow, combined_);
  }
  out.v_mps = cmd.v_mps;
  out.w_radps = cmd.w_radps;
  out.control = cmd.status;
  out.free_distance_m = cmd.free_distance_m;
  out.status = cmd.status == ControlStatus::collision_ahead ? NavStatus::collision_ahead : NavStatus::running;
  if (last_plan_status_ != PlanStatus::ok && std::abs(cmd.v_mps) < 1e-3 &&
      cmd.status != ControlStatus::rotating) {
    out.status = NavStatus::blocked;  // braked to a stop on the old path; the tree recovers
  }
  return out;
}

}  // namespace swath::nav
