// The paper's trees (Fig. 3) against scripted doubles, counted as Nav2's tree tests count.
#include "executor/mission/bt/trees.hpp"

#include <gtest/gtest.h>


#include "executor/mission/bt/bt_test_doubles.hpp"

#include "executor/mission/bt/alloc_counter.hpp"

namespace swath::exec::bt {
namespace {

using testing::Doubles;
using V = std::vector<std::string>;

// The navigation tree, as the mission's NavigateRoute subtree would run it.
struct Nav {
  Doubles d;
  Tree tree;
  explicit Nav(bool from_text = true) {
    auto r = from_text ? parse_tree(navigation_tree_text({}), d.factory())
                       : build_navigation_tree({}, d.factory());
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error());
    tree = std::move(r).value();
  }
  Status run(int max_ticks = 1000) {
    Status s = Status::running;
    for (int i = 0; i < max_ticks && s == Status::running; ++i) s = tree.tick(0.05 * i);
    return s;
  }
  V recoveries() const {
    V out;
    for (const auto& e : d.log) {
      if (e == "ClearCostmaps" || e == "Spin" || e == "Wait" || e == "BackUp") out.push_back(e);
    }
    return out;
  }
};

TEST(Trees, TextAndCodeBuildTheSameShapes) {
  Doubles a, b;
  auto mt = parse_tree(mission_tree_text(), a.factory());
  auto mc = build_mission_tree(b.factory());
  ASSERT_TRUE(mt.ok() && mc.ok());
  EXPECT_EQ(describe(*mt->root()), describe(*mc->root()));
  EXPECT_EQ(describe(*mt->root()),
            "fallback Mission\n"
            "  reactive_sequence WhileBatterySuffices\n"
            "    condition BatterySufficient\n"
            "    sequence Coverage\n"
            "      action ExtractRouteGoals\n"
            "      action Undock\n"
            "      action NavigateRoute\n"
            "      action Dock\n"
            "  action ReturnToDock\n");
  Nav t(true), c(false);
  EXPECT_EQ(describe(*t.tree.root()), describe(*c.tree.root()));
  EXPECT_EQ(describe(*t.tree.root()),
            "sequence Navigation\n"
            "  action GetToRouteStart\n"
            "  recovery FollowRoute retries=6\n"
            "    action PlanAndFollow\n"
            "    round_robin Recoveries\n"
            "      action ClearCostmaps\n"
            "      action Spin\n"
            "      action Wait\n"
            "      action BackUp\n");
  // Nav2's recovery parameters reach the leaves, from text and from code alike.
  for (Nav* n : {&t, &c}) {
    EXPECT_EQ(*n->d.attributes["Spin"].number("angle_rad", 0), 1.57);
    EXPECT_EQ(*n->d.attributes["Wait"].number("duration_s", 0), 5.0);
    EXPECT_EQ(*n->d.attributes["BackUp"].number("distance_m", 0), 0.30);
    EXPECT_EQ(*n->d.attributes["BackUp"].number("speed_mps", 0), 0.15);
  }
}

TEST(NavigationTree, AllSucceedingRunsNoRecovery) {
  Nav n;
  n.d["PlanAndFollow"].running_ticks = 20;
  EXPECT_EQ(n.run(), Status::success);
  EXPECT_EQ(n.d.log, (V{"GetToRouteStart", "PlanAndFollow"}));
}

TEST(NavigationTree, AlwaysFailingPlanExhaustsSixRetriesInRoundRobinOrder) {
  Nav n;
  n.d["PlanAndFollow"].outcomes = {Status::failure};
  n.d["PlanAndFollow"].running_ticks = 3;
  n.d["Spin"].running_ticks = 10;
  n.d["Wait"].running_ticks = 100;
  n.d["BackUp"].running_ticks = 7;
  EXPECT_EQ(n.run(), Status::failure);
  EXPECT_EQ(n.d["PlanAndFollow"].starts, 7);  // the first try and 6 retries
  EXPECT_EQ(n.recoveries(), (V{"ClearCostmaps", "Spin", "Wait", "BackUp", "ClearCostmaps", "Spin"}));
  EXPECT_EQ(n.d["ClearCostmaps"].starts, 2);
  EXPECT_EQ(n.d["Spin"].starts, 2);
  EXPECT_EQ(n.d["Wait"].starts, 1);
  EXPECT_EQ(n.d["BackUp"].starts, 1);
  for (const auto& e : n.d.log) EXPECT_EQ(e.rfind("halt", 0), std::string::npos) << e;
}

TEST(NavigationTree, RecoveryThenSuccessAndTheNextLegContinuesTheRoundRobin) {
  Nav n;
  n.d["PlanAndFollow"].outcomes = {Status::failure, Status::failure, Status::success,
                                   Status::failure, Status::success};
  EXPECT_EQ(n.run(), Status::success);
  EXPECT_EQ(n.recoveries(), (V{"ClearCostmaps", "Spin"}));
  n.d.log.clear();
  EXPECT_EQ(n.run(), Status::success);  // the next leg: the round robin kept its place
  EXPECT_EQ(n.d.log, (V{"GetToRouteStart", "PlanAndFollow", "Wait", "PlanAndFollow"}));
}

TEST(NavigationTree, AFailedRecoveryIsSkippedByTheRoundRobinWithoutUsingARetry) {
  Nav n;
  n.d["PlanAndFollow"].outcomes = {Status::failure, Status::success};
  n.d["ClearCostmaps"].outcomes = {Status::failure};
  EXPECT_EQ(n.run(), Status::success);
  EXPECT_EQ(n.d.log, (V{"GetToRouteStart", "PlanAndFollow", "ClearCostmaps", "Spin", "PlanAndFollow"}));
}

TEST(NavigationTree, AllRecoveriesFailingFailsAtOnce) {
  Nav n;
  n.d["PlanAndFollow"].outcomes = {Status::failure};
  for (auto r : {"ClearCostmaps", "Spin", "Wait", "BackUp"}) n.d[r].outcomes = {Status::failure};
  EXPECT_EQ(n.run(), Status::failure);
  EXPECT_EQ(n.d["PlanAndFollow"].starts, 1);
  EXPECT_EQ(n.recoveries(), (V{"ClearCostmaps", "Spin", "Wait", "BackUp"}));
}

TEST(NavigationTree, FailingToReachTheRouteStartSkipsTheRoute) {
  Nav n;
  n.d["GetToRouteStart"].outcomes = {Status::failure};
  EXPECT_EQ(n.run(), Status::failure);
  EXPECT_EQ(n.d["PlanAndFollow"].starts, 0);
}

// The mission tree with NavigateRoute as the real navigation subtree.
struct Mission {
  Nav nav;
  Doubles d;
  Tree tree;
  Mission() {
    auto f = [this](std::string_view name, const Attributes& a, std::string& e) -> std::unique_ptr<Node> {
      if (name == "NavigateRoute") return std::make_unique<Subtree>("NavigateRoute", *nav.tree.root());
      return d.factory()(name, a, e);
    };
    auto r = parse_tree(mission_tree_text(), f);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error());
    tree = std::move(r).value();
  }
  // Ticks until done; `on_tick(i)` may change the scripts.
  template <typename F>
  Status run(F on_tick, int max_ticks = 2000) {
    Status s = Status::running;
    for (int i = 0; i < max_ticks && s == Status::running; ++i) {
      on_tick(i);
      s = tree.tick(0.05 * i);
    }
    return s;
  }
};

TEST(MissionTree, ANormalMissionRunsItsStagesInOrder) {
  Mission m;
  m.nav.d["PlanAndFollow"].running_ticks = 50;
  EXPECT_EQ(m.run([](int) {}), Status::success);
  EXPECT_EQ(m.d.log, (V{"ExtractRouteGoals", "Undock", "Dock"}));
  EXPECT_EQ(m.nav.d.log, (V{"GetToRouteStart", "PlanAndFollow"}));
  EXPECT_EQ(m.d["ReturnToDock"].starts, 0);
  EXPECT_GE(m.d.flags["BatterySufficient"].checks, 50);  // checked on every tick
}

TEST(MissionTree, LowBatteryHaltsNavigationAndReturnsToDock) {
  Mission m;
  m.nav.d["PlanAndFollow"].running_ticks = 1000;
  m.d["ReturnToDock"].running_ticks = 5;
  const Status s = m.run([&](int i) {
    if (i == 30) m.d.flags["BatterySufficient"].value = false;
  });
  EXPECT_EQ(s, Status::success);
  EXPECT_EQ(m.nav.d["PlanAndFollow"].halts, 1);
  EXPECT_EQ(m.nav.d.log, (V{"GetToRouteStart", "PlanAndFollow", "halt PlanAndFollow"}));
  EXPECT_EQ(m.d.log, (V{"ExtractRouteGoals", "Undock", "ReturnToDock"}));
  EXPECT_EQ(m.d["Dock"].starts, 0);
}

TEST(MissionTree, HaltDuringARecoveryHaltsTheRecovery) {
  Mission m;
  m.nav.d["PlanAndFollow"].outcomes = {Status::failure};
  m.nav.d["ClearCostmaps"].outcomes = {Status::failure};
  m.nav.d["Spin"].running_ticks = 1000;
  m.run([&](int i) {
    if (i == 10) m.d.flags["BatterySufficient"].value = false;
  });
  EXPECT_EQ(m.nav.d["Spin"].halts, 1);
  EXPECT_EQ(m.nav.d["PlanAndFollow"].halts, 0);
  EXPECT_EQ(m.d["ReturnToDock"].starts, 1);
}

TEST(MissionTree, AFailedNavigationReturnsToDockAndAFailedReturnFailsTheMission) {
  Mission m;
  m.nav.d["PlanAndFollow"].outcomes = {Status::failure};
  m.d["ReturnToDock"].outcomes = {Status::failure};
  EXPECT_EQ(m.run([](int) {}), Status::failure);
  EXPECT_EQ(m.nav.d["PlanAndFollow"].starts, 7);
  EXPECT_EQ(m.d["Dock"].starts, 0);
  EXPECT_EQ(m.d["ReturnToDock"].starts, 1);
}

TEST(MissionTree, TickingAllocatesNothing) {
  Mission m;
  m.nav.d["PlanAndFollow"].outcomes = {Status::failure, Status::failure, Status::success};
  m.nav.d["PlanAndFollow"].running_ticks = 5;
  m.nav.d["Spin"].running_ticks = 5;
  m.d.record = m.nav.d.record = false;  // the doubles' event log would allocate
  const long before = swath::testing::allocations();
  Status s = Status::running;
  for (int i = 0; i < 200 && s == Status::running; ++i) s = m.tree.tick(0.05 * i);
  EXPECT_EQ(s, Status::success);
  EXPECT_EQ(swath::testing::allocations() - before, 0);
  EXPECT_EQ(m.nav.d["Spin"].starts, 1);
  EXPECT_EQ(m.nav.d["ClearCostmaps"].starts, 1);
}

}  // namespace
}  // namespace swath::exec::bt
