// Coverage planning hot paths: ordering 400 swaths, and whole plans of synthetic fields.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "planner/coverage/coverage.hpp"
#include "planner/coverage/order.hpp"

namespace swath::coverage {
namespace {

Ring rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }
Ring cw(Ring r) {
  std::reverse(r.begin(), r.end());
  return r;
}

// 400 swaths in 40 cells of 10 (a grid of blocks), each cell with its four ways in.
std::vector<Item> grid_items() {
  std::vector<Item> items;
  for (int cx = 0; cx < 8; ++cx) {
    for (int cy = 0; cy < 5; ++cy) {
      Item it;
      for (bool flip : {false, true}) {
        std::vector<Piece> ps;
        for (int s = 0; s < 10; ++s) {
          const int k = flip ? 9 - s : s;
          Point2 a{cx * 25.0, cy * 10.0 + k * 0.9}, b{cx * 25.0 + 20.0, cy * 10.0 + k * 0.9};
          if (s % 2 == 1) std::swap(a, b);
          ps.push_back({{a, b}, SegmentKind::swath});
        }
        it.variants.push_back(ps);
      }
      items.push_back(it);
    }
  }
  return items;
}

void BM_Order400SwathsIn40Cells(benchmark::State& state) {
  const auto items = grid_items();
  const CostFn cost = [](Point2 a, Point2 b) { return distance(a, b); };
  for (auto _ : state) benchmark::DoNotOptimize(order_items(items, {0, 0}, {0, 0}, cost));
}
BENCHMARK(BM_Order400SwathsIn40Cells)->Unit(benchmark::kMillisecond);

// A 360 m x 60 m field (400 swaths of 57 m), no obstacles; and a 120 m x 60 m field with 24
// obstacles (about 400 swath pieces in many cells), both with headland passes.
void BM_PlanOpenField400Swaths(benchmark::State& state) {
  const std::vector<PolygonWithHoles> a{{rect(0, 0, 60, 362), {}}};
  CoverageParams p;
  p.angle_rad = M_PI / 2;
  for (auto _ : state) benchmark::DoNotOptimize(plan_coverage(a, {1, -1, 0}, p));
}
BENCHMARK(BM_PlanOpenField400Swaths)->Unit(benchmark::kMillisecond);

void BM_PlanFieldWith24Obstacles(benchmark::State& state) {
  std::vector<Ring> holes;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 4; ++j) holes.push_back(cw(rect(8 + 18.0 * i, 6 + 13.0 * j, 12 + 18.0 * i, 10 + 13.0 * j)));
  }
  const std::vector<PolygonWithHoles> a{{rect(0, 0, 120, 60), holes}};
  CoverageParams p;
  for (auto _ : state) benchmark::DoNotOptimize(plan_coverage(a, {1, -1, 0}, p));
}
BENCHMARK(BM_PlanFieldWith24Obstacles)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace swath::coverage
