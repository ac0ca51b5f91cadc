// Ordering of coverage items (cells, headland loops): a sequence of visits minimising the
// transit between them under an obstacle-aware cost (shortest path through A), starting from
// a start point and returning to an end point. Greedy nearest neighbour with exact costs
// evaluated lazily in order of the Euclidean lower bound, then 2-opt (which may reverse items)
// and a per-item variant pass; small instances are solved exactly.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "formats/geo/geometry.hpp"
#include "formats/route/route.hpp"

namespace swath::coverage {

struct Piece {
  std::vector<Point2> points;
  SegmentKind kind = SegmentKind::swath;
};

// One item, several ways to drive it (start corner, first direction, loop start vertex);
// every variant may also be driven backwards.
struct Item {
  std::vector<std::vector<Piece>> variants;
};

struct Visit {
  std::size_t item = 0;
  std::size_t variant = 0;
  bool reversed = false;
};

Point2 entry_of(const Item& item, const Visit& v);
Point2 exit_of(const Item& item, const Visit& v);
std::vector<Piece> pieces_of(const Item& item, const Visit& v);

// cost(a, b) >= |a - b| is required (the search prunes with the Euclidean bound).
using CostFn = std::function<double(Point2, Point2)>;

struct OrderParams {
  // Up to this many items the order is exact (Held-Karp over items and their ways in, exact
  // costs evaluated lazily where the lower bound's optimum uses them); beyond, greedy + 2-opt.
  std::size_t exact_max_items = 12;
  std::size_t two_opt_max_items = 80;
  int max_passes = 30;
  // Weights of the legs from the start and back to the end (transits, not coverage).
  double start_weight = 1.0;
  double end_weight = 1.0;
};

std::vector<Visit> order_items(const std::vector<Item>& items, Point2 start, Point2 end,
                               const CostFn& cost, const OrderParams& params = {});
double tour_cost(const std::vector<Item>& items, const std::vector<Visit>& tour, Point2 start,
                 Point2 end, const CostFn& cost, const OrderParams& params = {});

}  // namespace swath::coverage
