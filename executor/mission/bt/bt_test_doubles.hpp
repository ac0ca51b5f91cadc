// Scripted action doubles for tree tests (Nav2's style: servers that fail on cue, counted).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "executor/mission/bt/bt_text.hpp"

namespace swath::exec::bt::testing {

// Each attempt runs `running_ticks` ticks, then returns the attempt's outcome (the last outcome
// repeats). Starts and halts are appended to a shared event log.
class ScriptedAction : public Action {
 public:
  ScriptedAction(std::string name, std::vector<std::string>& log, const bool& record)
      : Action(std::move(name)), log_(log), record_(record) {}
  std::vector<Status> outcomes{Status::success};
  int running_ticks = 0;
  int starts = 0;
  int halts = 0;
  double last_tick_s = -1.0;

 protected:
  Status on_tick(double t_s) override {
    last_tick_s = t_s;
    if (starting()) {
      ++starts;
      ticks_in_attempt_ = 0;
      if (record_) log_.push_back(name());
    }
    if (ticks_in_attempt_++ < running_ticks) return Status::running;
    const std::size_t i = static_cast<std::size_t>(starts - 1);
    return outcomes[i < outcomes.size() ? i : outcomes.size() - 1];
  }
  void on_stop() override {
    ++halts;
    if (record_) log_.push_back("halt " + name());
  }

 private:
  std::vector<std::string>& log_;
  const bool& record_;
  int ticks_in_attempt_ = 0;
};

// A condition whose answer the test sets.
struct Flag {
  bool value = true;
  int checks = 0;
};

// Makes ScriptedActions (and Flag-driven conditions for names in `conditions`) and keeps them
// by name; attributes are recorded so tests can check the parameters reached the leaves.
class Doubles {
 public:
  std::vector<std::string> log;
  bool record = true;  // off where a test counts allocations
  std::map<std::string, ScriptedAction*> actions;
  std::map<std::string, Flag> flags;
  std::map<std::string, Attributes> attributes;
  std::vector<std::string> conditions{"BatterySufficient"};

  ScriptedAction& operator[](const std::string& name) { return *actions.at(name); }

  LeafFactory factory() {
    return [this](std::string_view name, const Attributes& a, std::string&) -> std::unique_ptr<Node> {
      const std::string n(name);
      attributes[n] = a;
      for (const auto& c : conditions) {
        if (c == n) {
          Flag* f = &flags[n];
          return std::make_unique<Condition>(n, [f](double) { ++f->checks; return f->value; });
        }
      }
      auto act = std::make_unique<ScriptedAction>(n, log, record);
      actions[n] = act.get();
      return act;
    };
  }
};

}  // namespace swath::exec::bt::testing
