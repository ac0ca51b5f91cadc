#include "sim/runner/dropped_goals.hpp"

#include <nlohmann/json.hpp>

namespace swath::sim {

void DroppedGoals::on_record(std::string_view topic, double t_s, std::string_view json) {
  if (topic != "/goals/dropped") return;
  const auto j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded() || !j.contains("waypoint") || !j.contains("x") || !j.contains("y")) {
    ++malformed_;
    return;
  }
  DroppedGoalRecord d;
  d.waypoint = j.value("waypoint", 0u);
  d.reason = j.value("reason", std::string("unknown"));
  d.p = {j.value("x", 0.0), j.value("y", 0.0)};
  d.t_s = t_s;
  drops_.push_back(std::move(d));
}

void DroppedGoals::classify(const World& world, double keep_out_m) {
  for (DroppedGoalRecord& d : drops_) d.scenario_blocked = world.box_blocks(d.p, d.t_s, keep_out_m);
}

std::uint32_t DroppedGoals::scenario_blocked() const {
  std::uint32_t n = 0;
  for (const DroppedGoalRecord& d : drops_) n += d.scenario_blocked ? 1 : 0;
  return n;
}

}  // namespace swath::sim
