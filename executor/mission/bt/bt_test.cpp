#include "executor/mission/bt/bt.hpp"

#include <gtest/gtest.h>

#include "executor/mission/bt/bt_test_doubles.hpp"
#include "executor/mission/bt/bt_text.hpp"

namespace swath::exec::bt {
namespace {

using testing::Doubles;
using V = std::vector<std::string>;

Tree parse(const std::string& text, Doubles& d) {
  auto r = parse_tree(text, d.factory());
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error());
  return std::move(r).value();
}

TEST(Sequence, ResumesTheRunningChildWithoutReTickingEarlierOnes) {
  Doubles d;
  Tree t = parse("sequence\n  A\n  B\n", d);
  d["B"].running_ticks = 2;
  EXPECT_EQ(t.tick(0), Status::running);
  EXPECT_EQ(t.tick(1), Status::running);
  EXPECT_EQ(t.tick(2), Status::success);
  EXPECT_EQ(d["A"].starts, 1);
  EXPECT_EQ(d["B"].starts, 1);
  EXPECT_EQ(d["A"].last_tick_s, 0);
}

TEST(Sequence, FailureStopsAndRestartsFromTheFirstChild) {
  Doubles d;
  Tree t = parse("sequence\n  A\n  B\n  C\n", d);
  d["B"].outcomes = {Status::failure, Status::success};
  EXPECT_EQ(t.tick(0), Status::failure);
  EXPECT_EQ(d["C"].starts, 0);
  EXPECT_EQ(t.tick(1), Status::success);
  EXPECT_EQ(d.log, (V{"A", "B", "A", "B", "C"}));
}

TEST(ReactiveSequence, AConditionGoingFalseHaltsTheRunningAction) {
  Doubles d;
  d.conditions = {"Ok"};
  Tree t = parse("reactive_sequence\n  Ok\n  Work\n", d);
  d["Work"].running_ticks = 100;
  EXPECT_EQ(t.tick(0), Status::running);
  EXPECT_EQ(t.tick(1), Status::running);
  EXPECT_EQ(d.flags["Ok"].checks, 2);  // re-checked every tick
  d.flags["Ok"].value = false;
  EXPECT_EQ(t.tick(2), Status::failure);
  EXPECT_EQ(d["Work"].halts, 1);
  EXPECT_EQ(d["Work"].status(), Status::idle);
  EXPECT_EQ(d.log, (V{"Work", "halt Work"}));
}

TEST(Fallback, TriesTheNextChildOnFailureAndStopsAtTheFirstSuccess) {
  Doubles d;
  Tree t = parse("fallback\n  A\n  B\n  C\n", d);
  d["A"].outcomes = {Status::failure};
  d["B"].running_ticks = 1;
  EXPECT_EQ(t.tick(0), Status::running);
  EXPECT_EQ(t.tick(1), Status::success);
  EXPECT_EQ(d["A"].starts, 1);  // not re-ticked while B runs
  EXPECT_EQ(d["C"].starts, 0);
  d["B"].outcomes = {Status::success, Status::failure};
  d["B"].running_ticks = 0;
  d["C"].outcomes = {Status::failure};
  EXPECT_EQ(t.tick(2), Status::failure);
}

TEST(Recovery, CountsARetryOnlyWhenTheRecoverySucceeds) {
  Doubles d;
  Tree t = parse("recovery retries=2\n  Task\n  Fix\n", d);
  d["Task"].outcomes = {Status::failure};
  EXPECT_EQ(t.tick(0), Status::failure);
  EXPECT_EQ(d["Task"].starts, 3);
  EXPECT_EQ(d["Fix"].starts, 2);
  EXPECT_EQ(d.log, (V{"Task", "Fix", "Task", "Fix", "Task"}));
}

TEST(Recovery, AFailingRecoveryFailsTheNodeAtOnce) {
  Doubles d;
  Tree t = parse("recovery retries=6\n  Task\n  Fix\n", d);
  d["Task"].outcomes = {Status::failure};
  d["Fix"].outcomes = {Status::failure};
  EXPECT_EQ(t.tick(0), Status::failure);
  EXPECT_EQ(d["Task"].starts, 1);
  EXPECT_EQ(d["Fix"].starts, 1);
}

TEST(Recovery, SuccessResetsTheBudget) {
  Doubles d;
  Tree t = parse("recovery retries=1\n  Task\n  Fix\n", d);
  d["Task"].outcomes = {Status::failure, Status::success, Status::failure, Status::success};
  EXPECT_EQ(t.tick(0), Status::success);
  EXPECT_EQ(t.tick(1), Status::success);  // a fresh budget of one retry
  EXPECT_EQ(d["Fix"].starts, 2);
}

TEST(Recovery, RunningRecoveryIsResumedAndHaltedWithTheNode) {
  Doubles d;
  Tree t = parse("recovery retries=3\n  Task\n  Fix\n", d);
  d["Task"].outcomes = {Status::failure};
  d["Fix"].running_ticks = 5;
  EXPECT_EQ(t.tick(0), Status::running);
  EXPECT_EQ(t.tick(1), Status::running);
  EXPECT_EQ(d["Fix"].starts, 1);
  t.halt();
  EXPECT_EQ(d["Fix"].halts, 1);
  EXPECT_EQ(d["Task"].halts, 0);  // it was not running
}

// A safety stop halts the whole tree; a robot that keeps tripping must still run out of retries.
TEST(Recovery, AHaltKeepsTheRetriesSpentAndOnlyRefillStartsAfresh) {
  Doubles d;
  Tree t = parse("recovery retries=3\n  Task\n  Fix\n", d);
  d["Task"].outcomes = {Status::failure};
  d["Task"].running_ticks = 1;  // each attempt takes a tick: the halt lands in the next one
  auto* node = static_cast<Recovery*>(t.root());
  double t_s = 0.0;
  for (int k = 0; k < 20 && !node->exhausted(); ++k) {
    t.tick(t_s++);
    t.tick(t_s++);  // the attempt fails, a recovery succeeds, the next attempt starts
    t.halt();
  }
  EXPECT_TRUE(node->exhausted());
  EXPECT_EQ(d["Fix"].starts, 3);  // 3 retries over all the halts, not 3 after each
  node->refill();
  EXPECT_FALSE(node->exhausted());
  t.tick(t_s++);
  EXPECT_EQ(t.tick(t_s++), Status::running);  // a fresh budget: recovering and trying again
  EXPECT_EQ(d["Fix"].starts, 4);
}

TEST(RoundRobin, KeepsItsPositionBetweenAttempts) {
  Doubles d;
  Tree t = parse("round_robin\n  A\n  B\n  C\n", d);
  EXPECT_EQ(t.tick(0), Status::success);
  EXPECT_EQ(t.tick(1), Status::success);
  t.halt();
  EXPECT_EQ(t.tick(2), Status::success);
  EXPECT_EQ(t.tick(3), Status::success);
  EXPECT_EQ(d.log, (V{"A", "B", "C", "A"}));
}

TEST(RoundRobin, MovesOnPastFailuresAndFailsWhenAllFail) {
  Doubles d;
  Tree t = parse("round_robin\n  A\n  B\n  C\n", d);
  d["A"].outcomes = {Status::failure};
  EXPECT_EQ(t.tick(0), Status::success);  // A failed, B succeeded in the same tick
  EXPECT_EQ(d.log, (V{"A", "B"}));
  d["B"].outcomes = {Status::failure};
  d["C"].outcomes = {Status::failure};
  EXPECT_EQ(t.tick(1), Status::failure);  // C, A, B: three failures in a row
  EXPECT_EQ(d.log, (V{"A", "B", "C", "A", "B"}));
}

TEST(Text, ErrorsNameTheLine) {
  Doubles d;
  auto bad = [&](const std::string& text) {
    auto r = parse_tree(text, d.factory());
    EXPECT_FALSE(r.ok()) << text;
    return r.ok() ? std::string() : r.error();
  };
  EXPECT_NE(bad("sequence\n   A\n").find("line 2"), std::string::npos);
  EXPECT_NE(bad("sequence\n  A\n    B\n").find("line 3"), std::string::npos);  // leaf with child
  EXPECT_NE(bad("recovery\n  A\n  B\n").find("retries"), std::string::npos);
  EXPECT_NE(bad("recovery retries=1\n  A\n  B\n  C\n").find("exactly two"), std::string::npos);
  EXPECT_NE(bad("sequence\n").find("no children"), std::string::npos);
  EXPECT_NE(bad("A\nB\n").find("second root"), std::string::npos);
  EXPECT_NE(bad("sequence x=1\n  A\n").find("attribute"), std::string::npos);
  EXPECT_NE(bad("").find("empty"), std::string::npos);
  auto unknown = parse_tree("sequence\n  Nope\n", [](std::string_view, const Attributes&, std::string& e) {
    e = "no such leaf";
    return std::unique_ptr<Node>();
  });
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error(), "tree line 2: no such leaf");
}

TEST(Text, CommentsBlankLinesAndAttributes) {
  Doubles d;
  Tree t = parse("# a tree\n\nsequence Main  # the root\n  Spin angle_rad=1.57\n", d);
  EXPECT_EQ(describe(*t.root()), "sequence Main\n  action Spin\n");
  EXPECT_EQ(*d.attributes["Spin"].number("angle_rad", 0), 1.57);
  EXPECT_EQ(*d.attributes["Spin"].number("missing", 2.0), 2.0);
  d.attributes["Spin"].values.emplace_back("bad", "x1");
  EXPECT_FALSE(d.attributes["Spin"].number("bad", 0).has_value());
}

}  // namespace
}  // namespace swath::exec::bt
