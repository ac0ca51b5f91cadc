#include "planner/coverage/order.hpp"

#include <algorithm>
#include <cstdint>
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

namespace {

// Held-Karp over (set of items done, last item, its way of driving). Costs start as the
// Euclidean lower bound; after each solve the legs of the optimum that are still bounds get
// their exact cost, until the optimum uses exact legs only (then no other tour is cheaper).
std::vector<Visit> order_exact(const std::vector<Item>& items, Point2 start, Point2 end, const CostFn& cost,
                               const OrderParams& params) {
  const std::size_t n = items.size();
  // The distinct ways into and out of each item (a reversed variant often equals another).
  std::vector<std::vector<Visit>> ways(n);
  std::vector<Point2> pts;  // entry and exit of every way, indexed 2 * way + {0, 1}
  std::vector<std::size_t> first_way(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    first_way[i] = pts.size() / 2;
    for (std::size_t v = 0; v < items[i].variants.size(); ++v) {
      for (bool rev : {false, true}) {
        const Visit vis{i, v, rev};
        const Point2 e = entry_of(items[i], vis), x = exit_of(items[i], vis);
        bool dup = false;
        for (const Visit& o : ways[i]) dup = dup || (entry_of(items[i], o) == e && exit_of(items[i], o) == x);
        if (dup) continue;
        ways[i].push_back(vis);
        pts.push_back(e);
        pts.push_back(x);
      }
    }
  }
  first_way[n] = pts.size() / 2;
  const std::size_t m = first_way[n];  // ways in all
  std::vector<std::size_t> item_of(m);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = first_way[i]; k < first_way[i + 1]; ++k) item_of[k] = i;
  }
  // leg[a][b]: exit of way a (a == m: the start) to the entry of way b (b == m: the end).
  std::vector<double> leg((m + 1) * (m + 1));
  std::vector<char> exact((m + 1) * (m + 1), 0);
  auto from_pt = [&](std::size_t a) { return a == m ? start : pts[2 * a + 1]; };
  auto to_pt = [&](std::size_t b) { return b == m ? end : pts[2 * b]; };
  auto weight = [&](std::size_t a, std::size_t b) {
    return a == m ? params.start_weight : b == m ? params.end_weight : 1.0;
  };
  for (std::size_t a = 0; a <= m; ++a) {
    for (std::size_t b = 0; b <= m; ++b) leg[a * (m + 1) + b] = weight(a, b) * distance(from_pt(a), to_pt(b));
  }
  const std::size_t full = (std::size_t{1} << n) - 1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> dp((full + 1) * m);
  std::vector<std::uint32_t> parent((full + 1) * m);
  for (int round = 0; round < 200; ++round) {
    std::fill(dp.begin(), dp.end(), kInf);
    for (std::size_t k = 0; k < m; ++k) {
      dp[(std::size_t{1} << item_of[k]) * m + k] = leg[m * (m + 1) + k];
      parent[(std::size_t{1} << item_of[k]) * m + k] = static_cast<std::uint32_t>(m);
    }
    for (std::size_t mask = 1; mask <= full; ++mask) {
      for (std::size_t k = 0; k < m; ++k) {
        const double here = dp[mask * m + k];
        if (!(here < kInf)) continue;
        for (std::size_t j = 0; j < n; ++j) {
          if (mask & (std::size_t{1} << j)) continue;
          const std::size_t next = mask | (std::size_t{1} << j);
          for (std::size_t b = first_way[j]; b < first_way[j + 1]; ++b) {
            const double c = here + leg[k * (m + 1) + b];
            if (c < dp[next * m + b]) {
              dp[next * m + b] = c;
              parent[next * m + b] = static_cast<std::uint32_t>(k);
            }
          }
        }
      }
    }
    std::size_t last = 0;
    double best = kInf;
    for (std::size_t k = 0; k < m; ++k) {
      const double c = dp[full * m + k] + leg[k * (m + 1) + m];
      if (c < best) {
        best = c;
        last = k;
      }
    }
    std::vector<std::size_t> seq;
    for (std::size_t mask = full, k = last; k != m;) {
      seq.push_back(k);
      const std::size_t p = parent[mask * m + k];
      mask &= ~(std::size_t{1} << item_of[k]);
      k = p;
    }
    std::reverse(seq.begin(), seq.end());
    bool refined = false;
    auto settle = [&](std::size_t a, std::size_t b) {
      const std::size_t at = a * (m + 1) + b;
      if (exact[at]) return;
      exact[at] = 1;
      const double c = weight(a, b) * cost(from_pt(a), to_pt(b));
      if (c > leg[at] + 1e-9) refined = true;
      leg[at] = c;
    };
    settle(m, seq.front());
    for (std::size_t t = 1; t < seq.size(); ++t) settle(seq[t - 1], seq[t]);
    settle(seq.back(), m);
    if (!refined || round == 199) {
      std::vector<Visit> tour;
      for (std::size_t k : seq) tour.push_back(ways[item_of[k]][k - first_way[item_of[k]]]);
      return tour;
    }
  }
  return {};
}

}  // namespace

std::vector<Visit> order_items(const std::vector<Item>& items, Point2 start, Point2 end,
                               const CostFn& cost, const OrderParams& params) {
  if (!items.empty() && items.size() <= params.exact_max_items) return order_exact(items, start, end, cost, params);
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
