#include "executor/planning/grid_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <queue>
#include <random>
#include <vector>

namespace swath::nav {
namespace {

// Reference: plain Dijkstra with the same step cost, no heuristic, no tricks.
double dijkstra(const Costmap2D& m, Cell s, Cell g, double penalty) {
  const int w = m.width(), h = m.height();
  std::vector<double> dist(static_cast<std::size_t>(w * h), 1e18);
  using Q = std::pair<double, int>;
  std::priority_queue<Q, std::vector<Q>, std::greater<>> q;
  dist[static_cast<std::size_t>(m.index(s))] = 0.0;
  q.push({0.0, m.index(s)});
  while (!q.empty()) {
    auto [d, i] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(i)]) continue;
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const Cell n{x + dx, y + dy};
        if (!m.in_bounds(n) || impassable(m.cost(n))) continue;
        if (dx && dy && impassable(m.cost({n.x, y})) && impassable(m.cost({x, n.y}))) continue;
        const double nd = d + std::hypot(dx, dy) * (1.0 + penalty * m.cost(n) / 252.0);
        if (nd < dist[static_cast<std::size_t>(m.index(n))]) {
          dist[static_cast<std::size_t>(m.index(n))] = nd;
          q.push({nd, m.index(n)});
        }
      }
    }
  }
  return dist[static_cast<std::size_t>(m.index(g))];
}

TEST(GridPlanner, OptimalOnRandomSmallGrids) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cost(0, 252);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GridPlannerParams p;
  p.line_of_sight_shortcut = false;
  GridPlanner planner(30 * 30, p);
  int solved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Costmap2D m(30, 30, 0.1, {0.0, 0.0}, 0);
    for (int y = 0; y < 30; ++y) {
      for (int x = 0; x < 30; ++x) {
        const double r = u(rng);
        m.set_cost({x, y}, r < 0.2 ? kCostLethal : r < 0.25 ? kCostInscribed : r < 0.6 ? cost(rng) : 0);
      }
    }
    m.set_cost({1, 1}, 0);
    m.set_cost({28, 27}, 0);
    std::vector<Point2> path;
    path.reserve(2048);
    const Point2 goal = m.cell_centre({28, 27});
    const PlanStatus st = planner.plan(m, m.cell_centre({1, 1}), std::span(&goal, 1), path);
    const double ref = dijkstra(m, {1, 1}, {28, 27}, p.cost_penalty);
    if (ref > 1e17) {
      EXPECT_EQ(st, PlanStatus::no_path);
      continue;
    }
    ASSERT_EQ(st, PlanStatus::ok) << trial;
    EXPECT_NEAR(planner.last_leg_cost(), ref, 1e-3 * ref) << trial;
    for (const Point2& q : path) EXPECT_FALSE(impassable(m.cost_at(q)));
    ++solved;
  }
  EXPECT_GT(solved, 50);
}

TEST(GridPlanner, StraightLineBetweenGoalsWhenFree) {
  Costmap2D m(100, 100, 0.05, {0.0, 0.0}, 0);
  GridPlanner planner(100 * 100);
  std::vector<Point2> path;
  path.reserve(1024);
  const std::vector<Point2> goals = {{1.013, 1.5}, {2.0, 2.2}, {3.1, 2.9}};
  ASSERT_EQ(planner.plan(m, {0.5, 0.5}, goals, path), PlanStatus::ok);
  // Exactly start and goals: the shortcut removed every intermediate cell.
  ASSERT_EQ(path.size(), 4u);
  EXPECT_EQ(path[0], (Point2{0.5, 0.5}));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(path[static_cast<std::size_t>(i) + 1], goals[static_cast<std::size_t>(i)]);
}

TEST(GridPlanner, GoesAroundAWallAndKeepsOutOfHighCost) {
  Costmap2D m(100, 60, 0.05, {0.0, 0.0}, 0);
  for (int y = 0; y < 45; ++y) m.set_cost({50, y}, kCostLethal);
  // A band of high (passable) cost the shortcut must not cut through to save length.
  for (int y = 0; y < 60; ++y)
    for (int x = 20; x < 30; ++x) m.set_cost({x, y}, y < 50 ? 200 : 0);
  GridPlanner planner(100 * 60);
  std::vector<Point2> path;
  path.reserve(1024);
  const Point2 goal{4.5, 0.5};
  ASSERT_EQ(planner.plan(m, {0.5, 0.5}, std::span(&goal, 1), path), PlanStatus::ok);
  bool above_wall = false;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    for (double t = 0.0; t <= 1.0; t += 0.01) {
      const Point2 q = path[i] + t * (path[i + 1] - path[i]);
      ASSERT_FALSE(impassable(m.cost_at(q)));
      if (q.y > 45 * 0.05) above_wall = true;
    }
  }
  EXPECT_TRUE(above_wall);
  // The line-of-sight result costs no more than the plain A* optimum.
  GridPlannerParams plain;
  plain.line_of_sight_shortcut = false;
  GridPlanner astar(100 * 60, plain);
  std::vector<Point2> p2;
  p2.reserve(1024);
  ASSERT_EQ(astar.plan(m, {0.5, 0.5}, std::span(&goal, 1), p2), PlanStatus::ok);
  EXPECT_LT(path.size(), p2.size());
}

TEST(GridPlanner, RefusesImpassableGoalAndReportsLegsPlanned) {
  Costmap2D m(40, 40, 0.05, {0.0, 0.0}, 0);
  m.set_cost({30, 30}, kCostInscribed);
  GridPlanner planner(40 * 40);
  std::vector<Point2> path;
  path.reserve(256);
  const std::vector<Point2> goals = {{0.6, 0.6}, m.cell_centre({30, 30}), {1.8, 0.2}};
  int legs = -1;
  EXPECT_EQ(planner.plan(m, {0.1, 0.1}, goals, path, &legs), PlanStatus::goal_impassable);
  EXPECT_EQ(legs, 1);
  EXPECT_EQ(path.back(), goals[0]);
  const Point2 outside{5.0, 5.0};
  EXPECT_EQ(planner.plan(m, {0.1, 0.1}, std::span(&outside, 1), path), PlanStatus::goal_outside);
}

TEST(GridPlanner, StartInsideTheInscribedZoneEscapesByTheShortestWayButNeverThroughLethal) {
  Costmap2D m(40, 40, 0.05, {0.0, 0.0}, 0);
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 5; ++x) m.set_cost({x, y}, kCostInscribed);
  GridPlanner planner(40 * 40);
  std::vector<Point2> path;
  path.reserve(256);
  const Point2 goal{1.5, 1.0};
  EXPECT_EQ(planner.plan(m, m.cell_centre({4, 20}), std::span(&goal, 1), path), PlanStatus::ok);
  ASSERT_EQ(planner.plan(m, m.cell_centre({1, 20}), std::span(&goal, 1), path), PlanStatus::ok);
  // Out of the band first (straight east, 4 cells), not diagonally through it towards the goal.
  int inscribed_vertices = 0;
  for (const Point2& q : path) {
    if (m.cost_at(q) != kCostInscribed) continue;
    ++inscribed_vertices;
    EXPECT_EQ(m.world_to_cell(q).y, 20);
  }
  EXPECT_LE(inscribed_vertices, 4);
  // A lethal wall between the band and the rest: no way out.
  for (int y = 0; y < 40; ++y) m.set_cost({5, y}, kCostLethal);
  EXPECT_EQ(planner.plan(m, m.cell_centre({1, 20}), std::span(&goal, 1), path), PlanStatus::no_path);
}

// A search spread over calls (the navigator's coarse routing to far goals) never expands more
// cells per call than its budget and ends with the very path one plan() call gives, on random
// grids with and without a way through.
TEST(GridPlanner, ALegSpreadOverCallsIsBoundedPerCallAndGivesThePlanOfOneCall) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cost(0, 252);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GridPlanner once(60 * 60), spread(60 * 60);
  std::vector<Point2> a, b;
  a.reserve(2048);
  b.reserve(2048);
  const Point2 start{0.15, 0.15}, goal{5.75, 5.45};
  int found = 0, none = 0, max_calls = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Costmap2D m(60, 60, 0.1, {0.0, 0.0}, 0);
    for (int y = 0; y < 60; ++y) {
      for (int x = 0; x < 60; ++x) {
        const double r = u(rng);
        m.set_cost({x, y}, r < 0.3 ? kCostLethal : r < 0.6 ? cost(rng) : 0);
      }
    }
    m.set_cost(m.world_to_cell(start), 0);
    m.set_cost(m.world_to_cell(goal), 0);
    const PlanStatus one = once.plan(m, start, std::span(&goal, 1), a);
    ASSERT_EQ(spread.start_leg(m, start, goal), PlanStatus::in_progress);
    constexpr int kBudget = 50;
    PlanStatus st = PlanStatus::in_progress;
    int calls = 0, before = 0;
    while (st == PlanStatus::in_progress) {
      st = spread.continue_leg(m, kBudget, b);
      ASSERT_LE(spread.last_expansions() - before, kBudget);
      before = spread.last_expansions();
      ++calls;
    }
    ASSERT_EQ(st, one);
    EXPECT_EQ(spread.last_expansions(), once.last_expansions());
    EXPECT_GE(calls, once.last_expansions() / kBudget);
    max_calls = std::max(max_calls, calls);
    if (st == PlanStatus::ok) {
      ++found;
      EXPECT_EQ(b, a);
      EXPECT_DOUBLE_EQ(spread.last_leg_cost(), once.last_leg_cost());
    } else {
      ++none;
    }
  }
  EXPECT_GT(found, 5);
  EXPECT_GT(none, 5);
  EXPECT_GT(max_calls, 10);  // the searches were large enough to be spread
}

TEST(GridPlanner, StartLegRefusesWhatPlanRefuses) {
  Costmap2D m(20, 20, 0.1, {0.0, 0.0}, 0);
  m.set_cost({10, 10}, kCostLethal);
  GridPlanner p(20 * 20);
  std::vector<Point2> path;
  path.reserve(64);
  EXPECT_EQ(p.start_leg(m, {-1.0, 0.5}, {0.5, 0.5}), PlanStatus::start_outside);
  EXPECT_EQ(p.start_leg(m, {0.5, 0.5}, {5.0, 0.5}), PlanStatus::goal_outside);
  EXPECT_EQ(p.start_leg(m, {0.5, 0.5}, {1.05, 1.05}), PlanStatus::goal_impassable);
  // Start and goal in one cell: the straight pair, as plan() gives it.
  ASSERT_EQ(p.start_leg(m, {0.51, 0.52}, {0.58, 0.55}), PlanStatus::in_progress);
  ASSERT_EQ(p.continue_leg(m, 1, path), PlanStatus::ok);
  EXPECT_EQ(path, (std::vector<Point2>{{0.51, 0.52}, {0.58, 0.55}}));
}

}  // namespace
}  // namespace swath::nav
