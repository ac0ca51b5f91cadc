#include "planner/coverage/resample.hpp"

#include <algorithm>
#include <cmath>

namespace swath::coverage {
namespace {

// Appends the points strictly between a and b (gap <= d_max), then b.
void append_split(std::vector<Point2>& out, Point2 a, Point2 b, double d_max) {
  const double len = distance(a, b);
  const int pieces = std::max(1, static_cast<int>(std::ceil(len / d_max - 1e-9)));
  for (int k = 1; k < pieces; ++k) out.push_back(a + (static_cast<double>(k) / pieces) * (b - a));
  out.push_back(b);
}

}  // namespace

std::vector<Point2> resample(const std::vector<Point2>& w, const ResampleParams& params) {
  if (w.empty()) return {};
  std::vector<Point2> pass1{w.front()};
  for (std::size_t i = 1; i < w.size(); ++i) {
    const double l = distance(w[i], pass1.back());
    if (l > params.d_max_m) {
      append_split(pass1, pass1.back(), w[i], params.d_max_m);
    } else if (l >= params.d_min_m) {
      pass1.push_back(w[i]);
    }
  }
  const double thr_rad = params.alpha_thr_deg * M_PI / 180.0;
  std::vector<Point2> pass2{pass1.front()};
  for (std::size_t i = 1; i + 1 < pass1.size(); ++i) {
    const Point2 c = pass1[i + 1] - pass1[i - 1];
    const Point2 d = pass1[i] - pass1[i - 1];
    const double denom = norm(c) * norm(d);
    const double alpha = denom > 0.0 ? std::acos(std::clamp(dot(c, d) / denom, -1.0, 1.0)) : M_PI;
    if (alpha > thr_rad) pass2.push_back(pass1[i]);
  }
  if (pass1.size() > 1) pass2.push_back(pass1.back());
  std::vector<Point2> out{pass2.front()};
  for (std::size_t i = 1; i < pass2.size(); ++i) append_split(out, out.back(), pass2[i], params.d_max_m);
  return out;
}

}  // namespace swath::coverage
