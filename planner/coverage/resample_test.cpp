#include "planner/coverage/resample.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace swath::coverage {
namespace {

// Distance from p to the polyline.
double dist_to(const std::vector<Point2>& poly, Point2 p) {
  double best = 1e18;
  for (std::size_t i = 1; i < poly.size(); ++i) {
    const Point2 a = poly[i - 1], d = poly[i] - a;
    const double t = std::clamp(dot(p - a, d) / std::max(dot(d, d), 1e-18), 0.0, 1.0);
    best = std::min(best, distance(p, a + t * d));
  }
  return best;
}

// Symmetric Hausdorff distance between two polylines, sampled every 1 cm.
double hausdorff(const std::vector<Point2>& a, const std::vector<Point2>& b) {
  double h = 0.0;
  for (const auto* pair : {&a, &b}) {
    const auto& x = *pair;
    const auto& y = pair == &a ? b : a;
    for (std::size_t i = 1; i < x.size(); ++i) {
      const int n = std::max(1, static_cast<int>(distance(x[i - 1], x[i]) / 0.01));
      for (int k = 0; k <= n; ++k) h = std::max(h, dist_to(y, x[i - 1] + (double(k) / n) * (x[i] - x[i - 1])));
    }
  }
  return h;
}

TEST(Resample, StraightSwathIsUniformAtDmaxAndTurnsKeepTheirDensity) {
  // A 10 m straight with sparse points, then a densely sampled turn (0.45 m radius arc,
  // vertices 0.157 m apart: above d_min, so all are kept).
  std::vector<Point2> w{{0, 0}, {3, 0}, {10, 0}};
  for (int k = 1; k <= 9; ++k) {
    const double a = -M_PI / 2 + M_PI * k / 9.0;
    w.push_back({10 + 0.45 * std::cos(a), 0.45 + 0.45 * std::sin(a)});
  }
  const auto r = resample(w);
  ASSERT_GE(r.size(), 29u);
  for (std::size_t i = 1; i <= 20; ++i) EXPECT_NEAR(distance(r[i - 1], r[i]), 0.5, 1e-9) << i;
  // The arc's vertices are kept: the turn is sampled as densely as before.
  for (std::size_t k = 3; k < w.size(); ++k) {
    bool found = false;
    for (Point2 p : r) found = found || distance(p, w[k]) < 1e-12;
    EXPECT_TRUE(found) << "arc vertex " << k;
  }
  EXPECT_LT(hausdorff(w, r), 1e-6) << "the traced path is unchanged";
}

TEST(Resample, DropsNearCollinearAndTooClosePointsOnly) {
  // Collinear clutter every 0.04 m along a line, then a kink at (2, 0).
  std::vector<Point2> w;
  for (int i = 0; i <= 50; ++i) w.push_back({0.04 * i, 0.0});
  w.push_back({2.0, 2.0});
  const auto r = resample(w);
  for (std::size_t i = 1; i < r.size(); ++i) {
    EXPECT_LE(distance(r[i - 1], r[i]), 0.5 + 1e-9);
    EXPECT_GE(distance(r[i - 1], r[i]), 0.1 - 1e-9);
  }
  EXPECT_EQ(r.front(), w.front());
  EXPECT_EQ(r.back(), w.back());
  // The distance pass keeps one point per d_min, so the kink may move by less than d_min
  // (here it falls between kept points 1.92 and (2, 2)); the path moves no more than that.
  EXPECT_LT(hausdorff(w, r), 0.1);
  EXPECT_LT(r.size(), w.size() / 3);
}

TEST(Resample, AngleThresholdIsTheHundredthOfADegree) {
  // A vertex bent by 0.005 deg (alpha ~ 0.0025 deg) is dropped, one bent by 0.1 deg kept.
  for (const auto& [bend_deg, kept] : {std::pair{0.005, false}, std::pair{0.1, true}}) {
    const double b = bend_deg * M_PI / 180.0;
    const std::vector<Point2> w{{0, 0}, {0.4, 0}, {0.4 + 0.4 * std::cos(b), 0.4 * std::sin(b)}};
    const auto r = resample(w);
    bool has = false;
    for (Point2 p : r) has = has || distance(p, w[1]) < 1e-12;
    EXPECT_EQ(has, kept) << bend_deg;
  }
}

}  // namespace
}  // namespace swath::coverage
