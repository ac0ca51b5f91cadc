#include "planner/georef/georef.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace swath::georef {
namespace {

namespace fs = std::filesystem;

GreyImage from_mat(const cv::Mat& m) {
  GreyImage g;
  g.width = m.cols;
  g.height = m.rows;
  g.pixels.assign(m.datastart, m.dataend);
  return g;
}

TEST(Contours, ThreePixelPileKeepsItsArea) {
  cv::Mat m(40, 40, CV_8U, cv::Scalar(255));
  m(cv::Rect(10, 10, 3, 3)).setTo(0);
  m(cv::Rect(20, 5, 1, 1)).setTo(0);
  const auto obs = extract_obstacles(from_mat(m));
  ASSERT_EQ(obs.size(), 2u);
  for (const auto& o : obs) {
    const double a = signed_area_m2(o.outer);
    EXPECT_TRUE(std::abs(a - 9.0) < 1e-9 || std::abs(a - 1.0) < 1e-9) << a;
  }
}

TEST(Contours, DiagonalTouchIsTwoRegionsAndHolesAreCounted) {
  cv::Mat m(30, 30, CV_8U, cv::Scalar(255));
  m.at<std::uint8_t>(5, 5) = 0;
  m.at<std::uint8_t>(6, 6) = 0;
  cv::rectangle(m, cv::Rect(10, 10, 12, 12), cv::Scalar(0), 2);  // a frame with a hole
  const auto obs = extract_obstacles(from_mat(m));
  ASSERT_EQ(obs.size(), 3u);
  std::size_t holes = 0;
  for (const auto& o : obs) holes += o.holes;
  EXPECT_EQ(holes, 1u);
}

// Anti-aliased like the survey plans: drawn 8x larger, then area-averaged down, so each grey
// level is the pixel's true coverage.
cv::Mat antialiased_rotated_rect(cv::Point2f centre, cv::Size2f size, float angle_deg) {
  constexpr int kSuper = 8;
  cv::Mat big(400 * kSuper, 400 * kSuper, CV_8U, cv::Scalar(255));
  // Small pixel i covers big pixels 8i..8i+7: small coordinate x is big 8x + 3.5.
  const cv::RotatedRect rr(centre * kSuper + cv::Point2f(3.5f, 3.5f),
                           cv::Size2f(size.width * kSuper, size.height * kSuper), angle_deg);
  cv::Point2f c[4];
  rr.points(c);
  std::vector<cv::Point> pts;
  for (auto& p : c) pts.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  cv::fillPoly(big, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(0), cv::LINE_8);
  cv::Mat m;
  cv::resize(big, m, cv::Size(400, 400), 0, 0, cv::INTER_AREA);
  return m;
}

// Crack outlines quantise each edge to whole pixels; at 45 deg the threshold ties cost about 0.3 px
// of outward bias, the worst case, hence 1.5 %.
TEST(Contours, AntiAliasedRotatedRectangleAreaWithinOneAndAHalfPercent) {
  for (float angle : {0.f, 23.f, 45.f, 71.f}) {
    const cv::Mat m = antialiased_rotated_rect({200.3f, 190.7f}, {150.f, 80.f}, angle);
    const auto obs = extract_obstacles(from_mat(m));
    ASSERT_EQ(obs.size(), 1u);
    EXPECT_NEAR(signed_area_m2(obs[0].outer), 150.0 * 80.0, 0.015 * 150 * 80) << angle;
    EXPECT_LT(obs[0].outer.size(), 40u) << angle;  // staircases simplified away
  }
}

TEST(Contours, SmallRotatedPilesKeepTheirAreaOnAverage) {
  double sum = 0;
  int n = 0;
  for (float angle = 0; angle < 90; angle += 7) {
    const cv::Mat m = antialiased_rotated_rect({100.2f + angle, 101.6f}, {3.f, 3.f}, angle);
    for (const auto& o : extract_obstacles(from_mat(m))) {
      sum += signed_area_m2(o.outer);
      ++n;
    }
  }
  ASSERT_EQ(n, 13);
  EXPECT_NEAR(sum / n, 9.0, 0.9);  // within 10 % on average, not the 4 px2 of a shrunk outline
}

std::vector<ControlPoint> synthetic_points(const Similarity& t, int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uv(0, 1000);
  std::normal_distribution<double> click(0, 0.5);
  std::vector<ControlPoint> pts;
  for (int i = 0; i < n; ++i) {
    const double u = uv(rng), v = uv(rng);
    pts.push_back({"P" + std::to_string(i + 1), u + click(rng), v + click(rng), t.apply(u, v)});
  }
  return pts;
}

TEST(Similarity, RecoversKnownTransformAndExcludesTheWrongPoint) {
  const double s = 0.02, th = 1.1;
  const Similarity truth{s * std::cos(th), s * std::sin(th), 12.0, -40.0};
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    auto pts = synthetic_points(truth, 5, seed);
    pts[2].world = pts[2].world + Point2{1.5, -0.7};  // a wrong survey
    const FitResult r = fit_similarity(pts, "pts.csv");
    EXPECT_FALSE(r.inlier[2]) << seed;
    EXPECT_EQ(std::count(r.inlier.begin(), r.inlier.end(), true), 4);
    EXPECT_NEAR(r.transform.scale_m_per_px(), s, 1e-4);
    EXPECT_NEAR(r.transform.rotation_rad(), th, 2e-3);
    EXPECT_LT(r.rms_m, 0.03);
    EXPECT_GT(r.residual_m[2], 1.0);
    EXPECT_FALSE(r.warnings.empty());
  }
}

TEST(Similarity, CleanPointsAreAllInliers) {
  const Similarity truth{0.01, -0.004, 0, 0};
  const FitResult r = fit_similarity(synthetic_points(truth, 4, 7), "pts");
  EXPECT_EQ(std::count(r.inlier.begin(), r.inlier.end(), true), 4);
  for (double d : r.loo_residual_m) EXPECT_LT(d, 0.05);
}

TEST(Similarity, DegenerateInputsAreErrors) {
  const Similarity truth{0.01, 0, 0, 0};
  auto pts = synthetic_points(truth, 3, 3);
  EXPECT_THROW((void)fit_similarity({pts[0]}, "p"), std::runtime_error);
  auto dup = pts;
  dup[1] = dup[0];
  dup[1].id = "P9";
  EXPECT_THROW((void)fit_similarity(dup, "p"), std::runtime_error);
  std::vector<ControlPoint> line;
  for (int i = 0; i < 4; ++i) line.push_back({"L" + std::to_string(i), 100.0 * i, 50.0 * i, truth.apply(100.0 * i, 50.0 * i)});
  EXPECT_THROW((void)fit_similarity(line, "p"), std::runtime_error);
  // 1 km per pixel: no site plan is drawn like that.
  auto huge = pts;
  for (auto& c : huge) c.world = 1e5 * c.world;
  EXPECT_THROW((void)fit_similarity(huge, "p"), std::runtime_error);
}

TEST(Image, UnreadableFileIsAClearError) {
  const fs::path p = fs::temp_directory_path() / "swath_georef_bad.png";
  std::ofstream(p) << "not a png";
  try {
    (void)load_grey_image(p);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("swath_georef_bad.png"), std::string::npos);
  }
  EXPECT_THROW((void)load_grey_image("/nonexistent/x.png"), std::runtime_error);
}

}  // namespace
}  // namespace swath::georef
