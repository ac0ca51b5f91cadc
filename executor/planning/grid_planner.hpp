// Cost-aware 8-connected A* through a sequence of goals on a Costmap2D, followed by a
// cost-aware line-of-sight shortcut (Theta*-style post-processing), so the path between two
// goals with a clear view is the straight line the route intends. All buffers are sized at
// construction for the largest grid; plan() does not allocate.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "executor/costmap/costmap.hpp"
#include "formats/geo/geometry.hpp"

namespace swath::nav {

struct GridPlannerParams {
  // Step cost = length · (1 + cost_penalty · cost / 252) (Smac 2D's form and default).
  double cost_penalty = 2.0;
  // A shortcut replaces the A* sub-path only if its cost-weighted length is not larger.
  bool line_of_sight_shortcut = true;
  int max_path_points = 2048;
};

enum class PlanStatus : std::uint8_t {
  ok, start_outside, goal_outside, goal_impassable, no_path, path_too_long,
  in_progress,  // start_leg()/continue_leg(): the search goes on at the next call
};
const char* to_string(PlanStatus s);

class GridPlanner {
 public:
  // max_cells: the largest grid plan() will be given (width · height).
  GridPlanner(int max_cells, const GridPlannerParams& params = {});

  // Plans start → goals[0] → goals[1] → … into `path` (world points; the exact start and goal
  // positions are vertices). The start cell may have any cost (the robot is where it is);
  // every other cell must be passable (< 253). On failure `path` holds the legs planned so
  // far and `legs_planned` says how many goals were reached.
  PlanStatus plan(const Costmap2D& grid, Point2 start, std::span<const Point2> goals,
                  std::vector<Point2>& path, int* legs_planned = nullptr);

  // One leg spread over calls, for searches too large for a control cycle: start_leg() checks
  // the end cells and sets the search up (in_progress, or why not); each continue_leg()
  // expands at most `max_expansions` cells more and returns in_progress until the search ends,
  // then writes into `path` exactly what plan(grid, start, {goal}) would. The grid must not
  // change in between (a static map); plan() starts its own search.
  PlanStatus start_leg(const Costmap2D& grid, Point2 start, Point2 goal);
  PlanStatus continue_leg(const Costmap2D& grid, int max_expansions, std::vector<Point2>& path);

  // Cost of the last leg planned (units of cell-length · cost factor), for tests.
  double last_leg_cost() const { return last_leg_cost_; }
  int last_expansions() const { return expansions_; }  // cells expanded by the leg's search so far
  const GridPlannerParams& params() const { return params_; }

 private:
  PlanStatus plan_leg(const Costmap2D& grid, Cell start, Cell goal);
  void begin_search(const Costmap2D& grid, Cell start, Cell goal);
  PlanStatus search(const Costmap2D& grid, long max_expansions);
  // Appends the shortcut cell centres of the leg found (start and goal excluded).
  bool append_leg(const Costmap2D& grid, std::vector<Point2>& path, std::size_t cap) const;
  bool line_passable(const Costmap2D& grid, Cell a, Cell b, double* cost) const;
  double step_factor(std::uint8_t cost) const;

  GridPlannerParams params_;
  int max_cells_;
  std::vector<float> g_;
  std::vector<std::int32_t> parent_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint8_t> closed_;
  struct HeapEntry {
    float f;
    std::int32_t index;
  };
  std::vector<HeapEntry> heap_;
  std::vector<std::int32_t> leg_cells_;  // goal → start order
  std::uint32_t generation_ = 0;
  double last_leg_cost_ = 0.0;
  int expansions_ = 0;
  int goal_index_ = 0;     // the searching leg's goal cell
  bool escape_ = false;    // the searching leg starts inside the inscribed zone
  Point2 leg_start_, leg_goal_;
  bool leg_same_cell_ = false;
};

}  // namespace swath::nav
