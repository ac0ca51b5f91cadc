#include "planner/coverage/order.hpp"

#include <algorithm>
#include <limits>

namespace swath::coverage {

Point2 entry_of(const Item& item, const Visit& v) {
  const auto& ps = item.variants[v.variant];
  return v.reversed ? ps.back().points.back() : ps.front().points.front();
}

Point2 exit_of(const Item& item, const Visit& v) {
  const auto& ps = item.variants[v.variant];
  return v.reversed ? ps.front().points.front() : ps.back().points.back();
}

std::vector<Piece> pieces_of(const Item& item, const Visit& v) {
  std::vector<Piece> out = item.variants[v.variant];
  if (v.reversed) {
    std::reverse(out.begin(), out.end());
    for (auto& p : out) std::reverse(p.points.begin(), p.points.end());
  }
  return out;
}

double tour_cost(const std::vector<Item>& items, const std::vector<Visit>& tour, Point2 start,
                 Point2 end, const CostFn& cost, const OrderParams& params) {
  double total = 0.0;
  Point2 cur = start;
  for (std::size_t k = 0; k < tour.size(); ++k) {
    const Visit& v = tour[k];
    total += (k == 0 ? params.start_weight : 1.0) * cost(cur, entry_of(items[v.item], v));
    cur = exit_of(items[v.item], v);
  }
  return total + params.end_weight * cost(cur, end);
}

std::vector<Visit> order_items(const std::vector<Item>& items, Point2 start, Point2 end,
                               const CostFn& cost, const OrderParams& params) {
  std::vector<Visit> tour;
  std::vector<bool> done(items.size(), false);
  Point2 cur = start;
  struct Cand {
    double lower;
    Visit visit;
  };
  std::vector<Cand> cands;
  for (std::size_t step = 0; step < items.size(); ++step) {
    cands.clear();
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (done[i]) continue;
      for (std::size_t v = 0; v < items[i].variants.size(); ++v) {
        for (bool rev : {false, true}) {
          const Visit vis{i, v, rev};
          cands.push_back({distance(cur, entry_of(items[i], vis)), vis});
        }
      }
    }
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
      if (a.lower != b.lower) return a.lower < b.lower;
      if (a.visit.item != b.visit.item) return a.visit.item < b.visit.item;
      if (a.visit.variant != b.visit.variant) return a.visit.variant < b.visit.variant;
      return a.visit.reversed < b.visit.reversed;
    });
    double best = std::numeric_limits<double>::infinity();
    Visit best_v = cands.front().visit;
    for (const Cand& c : cands) {
      if (c.lower >= best) break;
      const double e = cost(cur, entry_of(items[c.visit.item], c.visit));
      if (e < best) {
        best = e;
        best_v = c.visit;
      }
    }
    tour.push_back(best_v);
    done[best_v.item] = true;
    cur = exit_of(items[best_v.item], best_v);
  }
  if (tour.size() > params.two_opt_max_items) return tour;

  auto entry = [&](std::size_t k) { return entry_of(items[tour[k].item], tour[k]); };
  auto exit = [&](std::size_t k) { return exit_of(items[tour[k].item], tour[k]); };
  const std::size_t n = tour.size();
  for (int pass = 0; pass < params.max_passes; ++pass) {
    bool improved = false;
    // 2-opt: reverse tour[i..j]; each item in it is then driven backwards.
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i; j < n; ++j) {
        const Point2 before = i == 0 ? start : exit(i - 1);
        const Point2 after = j + 1 == n ? end : entry(j + 1);
        const double ws = i == 0 ? params.start_weight : 1.0;
        const double we = j + 1 == n ? params.end_weight : 1.0;
        const double old_c = ws * cost(before, entry(i)) + we * cost(exit(j), after);
        // Exact costs may need a path search: skip moves the Euclidean bound already rules out.
        if (ws * distance(before, exit(j)) + we * distance(entry(i), after) >= old_c - 1e-6) continue;
        const double new_c = ws * cost(before, exit(j)) + we * cost(entry(i), after);
        if (new_c < old_c - 1e-6) {
          std::reverse(tour.begin() + static_cast<std::ptrdiff_t>(i), tour.begin() + static_cast<std::ptrdiff_t>(j) + 1);
          for (std::size_t k = i; k <= j; ++k) tour[k].reversed = !tour[k].reversed;
          improved = true;
        }
      }
    }
    // Variant pass: the best way to drive each item given its neighbours.
    for (std::size_t k = 0; k < n; ++k) {
      const Point2 before = k == 0 ? start : exit(k - 1);
      const Point2 after = k + 1 == n ? end : entry(k + 1);
      const double ws = k == 0 ? params.start_weight : 1.0;
      const double we = k + 1 == n ? params.end_weight : 1.0;
      const Visit orig = tour[k];
      double best = ws * cost(before, entry(k)) + we * cost(exit(k), after);
      Visit best_v = orig;
      for (std::size_t v = 0; v < items[orig.item].variants.size(); ++v) {
        for (bool rev : {false, true}) {
          tour[k] = {orig.item, v, rev};
          if (ws * distance(before, entry(k)) + we * distance(exit(k), after) >= best - 1e-6) continue;
          const double c = ws * cost(before, entry(k)) + we * cost(exit(k), after);
          if (c < best - 1e-6) {
            best = c;
            best_v = tour[k];
          }
        }
      }
      tour[k] = best_v;
      if (best_v.variant != orig.variant || best_v.reversed != orig.reversed) improved = true;
    }
    if (!improved) break;
  }
  return tour;
}

}  // namespace swath::coverage
