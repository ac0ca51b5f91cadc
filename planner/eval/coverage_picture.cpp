// Fig. 4 (right) of the paper: planned against executed sweep. Drawn straight from the span
// sets at about one row per pixel, so the picture shows what eta_c measured.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "planner/eval/coverage_eval.hpp"

namespace swath::eval {
namespace {

struct View {
  double min_x, max_y, px_per_m;
  cv::Point to_px(Point2 p) const {
    return {static_cast<int>(std::lround((p.x - min_x) * px_per_m)),
            static_cast<int>(std::lround((max_y - p.y) * px_per_m))};
  }
};

// Fills every span of `set` (rows in the grid's rotated frame) as a quad.
void fill_spans(cv::Mat& img, const View& v, const metrics::SpanSet& set, const cv::Scalar& colour) {
  const metrics::RowGrid& g = set.grid();
  const double c = std::cos(g.angle_rad), s = std::sin(g.angle_rad);
  auto world = [&](double u, double w) { return Point2{c * u - s * w, s * u + c * w}; };
  for (int r = 0; r < g.rows; ++r) {
    const double v0 = g.v0_m + r * g.cell_m, v1 = v0 + g.cell_m;
    for (const metrics::Span& sp : set.row(r)) {
      const cv::Point q[4] = {v.to_px(world(sp.u0, v0)), v.to_px(world(sp.u1, v0)),
                              v.to_px(world(sp.u1, v1)), v.to_px(world(sp.u0, v1))};
      cv::fillConvexPoly(img, q, 4, colour, cv::LINE_8);
    }
  }
}

std::vector<cv::Point> ring_px(const View& v, const Ring& r) {
  std::vector<cv::Point> out;
  for (Point2 p : r) out.push_back(v.to_px(p));
  return out;
}

}  // namespace

void write_coverage_png(const std::filesystem::path& file, const Route& route,
                        std::span<const TrajPoint> trajectory, int max_side_px) {
  Point2 lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
  for (Point2 p : route.boundary) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  if (!std::isfinite(lo.x)) throw std::invalid_argument("route has no boundary to draw");
  const double margin = 2.0;
  lo = lo - Point2{margin, margin};
  hi = hi + Point2{margin, margin};
  const double px_per_m = max_side_px / std::max(hi.x - lo.x, hi.y - lo.y);
  const View v{lo.x, hi.y, px_per_m};
  cv::Mat img(static_cast<int>((hi.y - lo.y) * px_per_m) + 1, static_cast<int>((hi.x - lo.x) * px_per_m) + 1,
              CV_8UC3, cv::Scalar(255, 255, 255));
  // Rows about a pixel high; the picture needs no more resolution than that.
  const CoverageSets sets = coverage_sets(route, trajectory, std::max(0.02, 0.8 / px_per_m));
  fill_spans(img, v, sets.plan, cv::Scalar(60, 60, 230));            // planned: red where missed
  fill_spans(img, v, sets.executed, cv::Scalar(200, 200, 200));      // executed outside the plan: grey
  fill_spans(img, v, sets.executed.intersect(sets.plan), cv::Scalar(80, 180, 60));  // green
  const std::vector<std::vector<cv::Point>> boundary{ring_px(v, route.boundary)};
  cv::polylines(img, boundary, true, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  // Obstacles: outlined and hatched at 45°.
  for (const Ring& o : route.obstacles) {
    const std::vector<std::vector<cv::Point>> poly{ring_px(v, o)};
    cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
    cv::fillPoly(mask, poly, cv::Scalar(255));
    cv::Mat stripes(img.size(), CV_8UC1, cv::Scalar(0));
    const int step = std::max(4, static_cast<int>(0.25 * px_per_m));
    for (int d = -img.rows; d < img.cols; d += step)
      cv::line(stripes, {d, 0}, {d + img.rows, img.rows}, cv::Scalar(255), 1);
    cv::Mat both;
    cv::bitwise_and(mask, stripes, both);
    img.setTo(cv::Scalar(40, 40, 40), both);
    cv::polylines(img, poly, true, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
  }
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    if (trajectory[i].t_s - trajectory[i - 1].t_s > 1.0) continue;
    cv::line(img, v.to_px(trajectory[i - 1].pose.position()), v.to_px(trajectory[i].pose.position()),
             cv::Scalar(40, 90, 20), 1, cv::LINE_AA);
  }
  cv::putText(img, "green: executed over planned   red: planned, not swept   striped: obstacles",
              {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(file.string(), img)) throw std::runtime_error(file.string() + ": cannot write PNG");
}

}  // namespace swath::eval
