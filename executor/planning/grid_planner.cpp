#include "executor/planning/grid_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swath::nav {

const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::ok: return "ok";
    case PlanStatus::start_outside: return "start_outside";
    case PlanStatus::goal_outside: return "goal_outside";
    case PlanStatus::goal_impassable: return "goal_impassable";
    case PlanStatus::no_path: return "no_path";
    case PlanStatus::path_too_long: return "path_too_long";
    case PlanStatus::in_progress: return "in_progress";
  }
  return "?";
}

GridPlanner::GridPlanner(int max_cells, const GridPlannerParams& params)
    : params_(params), max_cells_(max_cells) {
  const auto n = static_cast<std::size_t>(max_cells);
  g_.assign(n, 0.f);
  parent_.assign(n, -1);
  stamp_.assign(n, 0);
  closed_.assign(n, 0);
  // Lazy deletion: a cell is pushed at most once per improvement, at most 8 times.
  heap_.reserve(8 * n + 1);
  leg_cells_.reserve(n);
}

double GridPlanner::step_factor(std::uint8_t cost) const {
  return 1.0 + params_.cost_penalty * static_cast<double>(cost) / kCostMaxNonObstacle;
}

namespace {
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
constexpr double kEscapeFactor = 20.0;
constexpr float kLen[8] = {1.f, 1.f, 1.f, 1.f, 1.41421356f, 1.41421356f, 1.41421356f, 1.41421356f};

float octile(Cell a, Cell b) {
  const int dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
  return static_cast<float>(std::max(dx, dy) + (1.41421356 - 1.0) * std::min(dx, dy));
}
}  // namespace

void GridPlanner::begin_search(const Costmap2D& grid, Cell start, Cell goal) {
  ++generation_;
  if (generation_ == 0) {  // wrapped: stamps from 2^32 searches ago would alias
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    generation_ = 1;
  }
  heap_.clear();
  const int s = grid.index(start);
  goal_index_ = grid.index(goal);
  stamp_[s] = generation_;
  g_[s] = 0.f;
  parent_[s] = -1;
  closed_[s] = 0;
  heap_.push_back({octile(start, goal), s});
  expansions_ = 0;
  // A robot that starts inside the inscribed zone (an obstacle came to it, or it was pushed)
  // may leave through inscribed cells, at a steep price so it takes the shortest way out;
  // lethal cells stay closed.
  escape_ = impassable(grid.data()[static_cast<std::size_t>(s)]);
}

PlanStatus GridPlanner::search(const Costmap2D& grid, long max_expansions) {
  const int w = grid.width();
  const auto cells = grid.data();
  const int gi = goal_index_;
  const Cell goal{gi % w, gi / w};
  auto cmp = [](const HeapEntry& a, const HeapEntry& b) { return a.f > b.f; };
  auto closed_cell = [escape = escape_](std::uint8_t c) { return escape ? c >= kCostLethal : impassable(c); };
  long budget = max_expansions;
  while (!heap_.empty()) {
    const int i = heap_.front().index;
    if (!closed_[i] && budget-- <= 0) return PlanStatus::in_progress;
    std::pop_heap(heap_.begin(), heap_.end(), cmp);
    heap_.pop_back();
    if (closed_[i]) continue;
    closed_[i] = 1;
    ++expansions_;
    if (i == gi) {
      last_leg_cost_ = g_[i];
      leg_cells_.clear();
      for (int c = i; c != -1; c = parent_[c]) leg_cells_.push_back(c);
      return PlanStatus::ok;
    }
    const int x = i % w, y = i / w;
    for (int k = 0; k < 8; ++k) {
      const Cell n{x + kDx[k], y + kDy[k]};
      if (!grid.in_bounds(n)) continue;
      const int ni = grid.index(n);
      const std::uint8_t c = cells[static_cast<std::size_t>(ni)];
      if (closed_cell(c)) continue;
      if (k >= 4) {
        // No corner cutting between two closed cells.
        if (closed_cell(cells[static_cast<std::size_t>(y * w + n.x)]) &&
            closed_cell(cells[static_cast<std::size_t>(n.y * w + x)])) continue;
      }
      const double factor = impassable(c) ? kEscapeFactor : step_factor(c);
      const float ng = g_[i] + kLen[k] * static_cast<float>(factor);
      if (stamp_[ni] != generation_) {
        stamp_[ni] = generation_;
        closed_[ni] = 0;
      } else if (closed_[ni] || ng >= g_[ni]) {
        continue;
      }
      g_[ni] = ng;
      parent_[ni] = i;
      heap_.push_back({ng + octile(n, goal), ni});
      std::push_heap(heap_.begin(), heap_.end(), cmp);
    }
  }
  return PlanStatus::no_path;
}

PlanStatus GridPlanner::plan_leg(const Costmap2D& grid, Cell start, Cell goal) {
  begin_search(grid, start, goal);
  return search(grid, std::numeric_limits<long>::max());
}

bool GridPlanner::line_passable(const Costmap2D& grid, Cell a, Cell b, double* cost) const {
  // Every cell the centre-to-centre segment touches (Amanatides-Woo); at an exact corner
  // both side cells count, so a shortcut never clips a blocked cell's corner.
  const int dx = b.x - a.x, dy = b.y - a.y;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inv_x = dx != 0 ? 1.0 / std::abs(dx) : 1e30, inv_y = dy != 0 ? 1.0 / std::abs(dy) : 1e30;
  double t_max_x = 0.5 * inv_x, t_max_y = 0.5 * inv_y;  // segment parameter of the next crossing
  int x = a.x, y = a.y;
  double factor_sum = 0.0;
  int n = 0;
  auto visit = [&](int cx, int cy) {
    const std::uint8_t c = grid.cost({cx, cy});
    if (impassable(c)) return false;
    factor_sum += step_factor(c);
    ++n;
    return true;
  };
  while (x != b.x || y != b.y) {
    if (std::abs(t_max_x - t_max_y) < 1e-12) {
      if (!visit(x + sx, y) || !visit(x, y + sy)) return false;
      x += sx;
      y += sy;
      t_max_x += inv_x;
      t_max_y += inv_y;
    } else if (t_max_x < t_max_y) {
      x += sx;
      t_max_x += inv_x;
    } else {
      y += sy;
      t_max_y += inv_y;
    }
    if (!visit(x, y)) return false;
  }
  const double len = std::hypot(dx, dy);
  *cost = n > 0 ? len * factor_sum / n : 0.0;
  return true;
}

bool GridPlanner::append_leg(const Costmap2D& grid, std::vector<Point2>& path, std::size_t cap) const {
  // leg_cells_ runs goal → start; walk it start → goal, shortcutting by line of sight.
  const int m = static_cast<int>(leg_cells_.size());
  auto cell_of = [&](int k) {
    const int i = leg_cells_[static_cast<std::size_t>(m - 1 - k)];
    return Cell{i % grid.width(), i / grid.width()};
  };
  int anchor = 0;
  while (anchor < m - 1) {
    int next = anchor + 1;
    if (params_.line_of_sight_shortcut) {
      const Cell a = cell_of(anchor);
      const float ga = g_[static_cast<std::size_t>(leg_cells_[static_cast<std::size_t>(m - 1 - anchor)])];
      for (int j = anchor + 2; j < m; ++j) {
        const int ij = leg_cells_[static_cast<std::size_t>(m - 1 - j)];
        double line_cost = 0.0;
        if (!line_passable(grid, a, cell_of(j), &line_cost)) break;
        if (line_cost > (g_[static_cast<std::size_t>(ij)] - ga) * (1.0 + 1e-6) + 1e-9) continue;
        next = j;
      }
    }
    if (next < m - 1) {
      if (path.size() >= cap) return false;
      path.push_back(grid.cell_centre(cell_of(next)));
    }
    anchor = next;
  }
  return true;
}

PlanStatus GridPlanner::start_leg(const Costmap2D& grid, Point2 start, Point2 goal) {
  if (grid.width() * grid.height() > max_cells_) return PlanStatus::path_too_long;
  const Cell from = grid.world_to_cell(start);
  if (!grid.in_bounds(from)) return PlanStatus::start_outside;
  const Cell to = grid.world_to_cell(goal);
  if (!grid.in_bounds(to)) return PlanStatus::goal_outside;
  if (impassable(grid.cost(to))) return PlanStatus::goal_impassable;
  leg_start_ = start;
  leg_goal_ = goal;
  leg_same_cell_ = to == from;
  if (!leg_same_cell_) begin_search(grid, from, to);
  return PlanStatus::in_progress;
}

PlanStatus GridPlanner::continue_leg(const Costmap2D& grid, int max_expansions, std::vector<Point2>& path) {
  if (!leg_same_cell_) {
    const PlanStatus st = search(grid, max_expansions);
    if (st != PlanStatus::ok) return st;
  }
  path.clear();
  const std::size_t cap = std::min(path.capacity(), static_cast<std::size_t>(params_.max_path_points));
  path.push_back(leg_start_);
  if (!leg_same_cell_ && !append_leg(grid, path, cap)) return PlanStatus::path_too_long;
  if (path.size() >= cap) return PlanStatus::path_too_long;
  path.push_back(leg_goal_);
  return PlanStatus::ok;
}

PlanStatus GridPlanner::plan(const Costmap2D& grid, Point2 start, std::span<const Point2> goals,
                             std::vector<Point2>& path, int* legs_planned) {
  path.clear();
  if (legs_planned) *legs_planned = 0;
  if (grid.width() * grid.height() > max_cells_) return PlanStatus::path_too_long;
  Cell from = grid.world_to_cell(start);
  if (!grid.in_bounds(from)) return PlanStatus::start_outside;
  const std::size_t cap = std::min(path.capacity(), static_cast<std::size_t>(params_.max_path_points));
  path.push_back(start);
  for (std::size_t gidx = 0; gidx < goals.size(); ++gidx) {
    const Cell to = grid.world_to_cell(goals[gidx]);
    if (!grid.in_bounds(to)) return PlanStatus::goal_outside;
    if (impassable(grid.cost(to))) return PlanStatus::goal_impassable;
    if (!(to == from)) {
      const PlanStatus st = plan_leg(grid, from, to);
      if (st != PlanStatus::ok) return st;
      if (!append_leg(grid, path, cap)) return PlanStatus::path_too_long;
    }
    if (path.size() >= cap) return PlanStatus::path_too_long;
    path.push_back(goals[gidx]);
    from = to;
    if (legs_planned) *legs_planned = static_cast<int>(gidx) + 1;
  }
  return PlanStatus::ok;
}

}  // namespace swath::nav
