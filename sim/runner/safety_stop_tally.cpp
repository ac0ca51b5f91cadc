#include "sim/runner/safety_stop_tally.hpp"

#include <nlohmann/json.hpp>

namespace swath::sim {
namespace {

std::set<std::string> split_faults(const std::string& list) {
  std::set<std::string> out;
  std::size_t i = 0;
  while (i < list.size()) {
    std::size_t j = list.find(',', i);
    if (j == std::string::npos) j = list.size();
    std::size_t a = i, b = j;
    while (a < b && list[a] == ' ') ++a;
    while (b > a && list[b - 1] == ' ') --b;
    if (b > a) out.insert(list.substr(a, b - a));
    i = j + 1;
  }
  return out;
}

bool stale_sensor(const std::string& fault) {
  return fault.size() > 6 && fault.compare(fault.size() - 6, 6, "_stale") == 0;
}

}  // namespace

void SafetyStopTally::on_record(std::string_view topic, std::string_view json) {
  if (topic != "/mission/state") return;
  const auto j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return;
  on_state(j.value("state", std::string()), j.value("faults", std::string()));
}

void SafetyStopTally::on_state(const std::string& state, const std::string& faults) {
  const bool stopped = state == "safety_stop";
  const std::set<std::string> now = stopped ? split_faults(faults) : std::set<std::string>{};
  if (stopped && started_) {
    if (prev_state_ != "safety_stop") {
      ++stops_;
      if (!per_stop_.empty()) per_stop_ += "; ";
      per_stop_ += faults;
    }
    bool new_stale = false;
    for (const std::string& f : now) {
      faults_.insert(f);
      new_stale = new_stale || (stale_sensor(f) && prev_faults_.count(f) == 0);
    }
    if (new_stale) ++stale_stops_;
  }
  prev_state_ = state;
  prev_faults_ = now;
  if (!stopped && state != "idle") started_ = true;
}

}  // namespace swath::sim
