// Mission progress: the mission tree's tick, its end (finished or failed), and the checkpoint
// of the goals reached so a reboot resumes at the right goal.
#include "executor/app/executor_impl.hpp"

namespace swath::exec {

void Executor::Impl::tick_mission(double t_s) {
  if (done) return;
  leaf_state_ = state_;
  docking_active = false;
  const Status s = mission_tree.tick(t_s);
  note_route_progress();
  for (const bt::Recovery* r : recovery_nodes) {
    if (r->exhausted()) park("recovery retries spent: the route stayed blocked");
  }
  // A budget spent in this tick (a leaf parked): hold still rather than carry on failing.
  if (parked) {
    hold_parked();
    return;
  }
  if (nav_tree.root()->status() == Status::failure) nav_failed = true;
  if (s == Status::running) {
    set_state(leaf_state_);
    return;
  }
  if (s == Status::success && !goals.done() && !nav_failed) {
    // Back from charging: the next tick starts the mission tree again, resuming coverage.
    // Without a goal reached since the last time, that would loop: the budget bounds it.
    if (!cycle_budget.spend()) {
      park(cycle_budget.what());
      hold_parked();
      return;
    }
    set_state(MissionState::charging);
    return;
  }
  done = true;
  const bool ok = s == Status::success && goals.done() && !nav_failed;
  set_state(ok ? MissionState::finished : MissionState::failed);
  if (ok && checkpoint_enabled) ckpt_writer.clear();
  maybe_checkpoint(t_s, true);
}

void Executor::Impl::note_route_progress() {
  const std::uint32_t n = goals.goals_reached() + goals.goals_dropped();
  if (n == route_progress) return;
  route_progress = n;
  for (bt::Recovery* r : recovery_nodes) r->refill();
  route_start_budget.refill();
  cycle_budget.refill();
}

void Executor::Impl::maybe_checkpoint(double t_s, bool force) {
  if (!checkpoint_enabled || (done && state_ == MissionState::finished)) return;
  const bool changed = goals.goals_reached() != ckpt_reached || goals.postponements() != ckpt_post ||
                       goals.goals_dropped() != ckpt_dropped;
  if (!changed || (!force && t_s - last_ckpt_s < cfg.checkpoint_min_period_s)) return;
  goals.checkpoint(goal_ckpt);
  ckpt.plan_hash = plan_hash;
  ckpt.next_goal_index = goal_ckpt.next_in_order;
  ckpt.goals_reached = goal_ckpt.reached;
  ckpt.goals_dropped = goal_ckpt.dropped;
  ckpt.postponements = goal_ckpt.postponements;
  ckpt.dockings = dockings;
  ckpt.deferred.clear();
  for (const auto& d : goal_ckpt.deferred) ckpt.deferred.push_back({d.waypoint, d.postponements});
  ckpt_writer.save(ckpt);  // a failed write is counted (status().checkpoint_failures), not retried
  last_ckpt_s = t_s;
  ckpt_reached = goals.goals_reached();
  ckpt_post = goals.postponements();
  ckpt_dropped = goals.goals_dropped();
}

}  // namespace swath::exec
