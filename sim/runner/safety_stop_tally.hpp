// The executor's safety stops as its mission log tells them: each /mission/state record
// carries the state and the active faults (executor/mission/safety describe_faults names,
// comma-separated). Both runners read them this way, the lockstep runner as the records are
// flushed, the two-process runner from the child's log. The executor holds a safety stop at
// start-up until its sensors are fresh; what counts is a stop after it set off.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace swath::sim {

class SafetyStopTally {
 public:
  // One /mission/state record's JSON; other records are ignored.
  void on_record(std::string_view topic, std::string_view json);
  void on_state(const std::string& state, const std::string& faults);

  std::uint32_t stops() const { return stops_; }  // entries into safety_stop after setting off
  // Stops a stale-sensor fault began (or joined) after setting off.
  std::uint32_t stale_sensor_stops() const { return stale_stops_; }
  std::vector<std::string> faults() const { return {faults_.begin(), faults_.end()}; }  // distinct, sorted
  // The faults of each stop as it began, "; " between stops.
  const std::string& per_stop() const { return per_stop_; }

 private:
  bool started_ = false;
  std::string prev_state_;
  std::set<std::string> prev_faults_;
  std::set<std::string> faults_;
  std::uint32_t stops_ = 0, stale_stops_ = 0;
  std::string per_stop_;
};

}  // namespace swath::sim
