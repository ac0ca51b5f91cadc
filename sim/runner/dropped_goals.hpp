// The goals the executor gave up (its /goals/dropped records), and which of them the scenario
// made unservable: a box present at the time within the robot's keep-out distance (footprint
// radius plus the site's safety margin) of the goal. Only those count as served for
// mission_success; every other drop is a goal the mission failed to cover.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "formats/geo/geometry.hpp"
#include "sim/world/world.hpp"

namespace swath::sim {

struct DroppedGoalRecord {
  std::uint32_t waypoint = 0;
  std::string reason;  // the executor's: "blocked" or "unreachable"
  Point2 p;
  double t_s = 0.0;
  bool scenario_blocked = false;
};

class DroppedGoals {
 public:
  // Takes /goals/dropped records; others are ignored, malformed ones are counted.
  void on_record(std::string_view topic, double t_s, std::string_view json);
  void classify(const World& world, double keep_out_m);
  const std::vector<DroppedGoalRecord>& drops() const { return drops_; }
  std::uint32_t scenario_blocked() const;
  std::uint32_t malformed() const { return malformed_; }

 private:
  std::vector<DroppedGoalRecord> drops_;
  std::uint32_t malformed_ = 0;
};

}  // namespace swath::sim
