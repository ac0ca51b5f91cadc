#include "executor/control/path_handling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace swath::nav {
namespace {

// (0,0) → (1,0) → (2,0) → (2,1): a left corner at vertex 2.
const std::vector<Point2> kLeftCorner{{0, 0}, {1, 0}, {2, 0}, {2, 1}};

TEST(PathHandling, ProjectsOntoTheNearestSegmentAndMeasuresWhatIsLeft) {
  const PathProjection at = project_onto_path(kLeftCorner, {1.3, 0.2});
  EXPECT_EQ(at.segment, 1u);
  EXPECT_NEAR(at.point.x, 1.3, 1e-12);
  EXPECT_NEAR(at.point.y, 0.0, 1e-12);
  EXPECT_NEAR(at.remaining_m, 0.7 + 1.0, 1e-12);
}

TEST(PathHandling, ProjectionBehindTheStartIsTheStart) {
  const PathProjection at = project_onto_path(kLeftCorner, {-0.5, 0.1});
  EXPECT_EQ(at.segment, 0u);
  EXPECT_EQ(at.point, (Point2{0, 0}));
  EXPECT_NEAR(at.remaining_m, 3.0, 1e-12);
}

TEST(PathHandling, ProjectionSearchesTheWholePathNotOnlyAhead) {
  // A hairpin: out along y = 0, back along y = 0.4. A robot beside the way back is on it.
  const std::vector<Point2> hairpin{{0, 0}, {2, 0}, {2, 0.4}, {0, 0.4}};
  const PathProjection at = project_onto_path(hairpin, {1.0, 0.35});
  EXPECT_EQ(at.segment, 2u);
  EXPECT_NEAR(at.point.y, 0.4, 1e-12);
  EXPECT_NEAR(at.remaining_m, 1.0, 1e-12);
}

TEST(PathHandling, PathHasVertexWithinAMillimetre) {
  EXPECT_TRUE(path_has_vertex(kLeftCorner, {2.0005, 0.0}));
  EXPECT_FALSE(path_has_vertex(kLeftCorner, {2.002, 0.0}));
}

TEST(PathHandling, FindsTheFirstCornerAheadItsDistanceAndTurn) {
  const PathProjection at = project_onto_path(kLeftCorner, {0.5, 0.0});
  const Point2 none{1e300, 1e300};
  const CornerAhead c = find_corner_ahead(kLeftCorner, at, none, 0.785, 0.04);
  EXPECT_EQ(c.vertex, 2u);
  EXPECT_NEAR(c.distance_m, 1.5, 1e-12);
  EXPECT_NEAR(c.turn_rad, M_PI / 2, 1e-12);
  // A right turn is negative.
  const std::vector<Point2> right{{0, 0}, {1, 0}, {2, 0}, {2, -1}};
  EXPECT_NEAR(find_corner_ahead(right, at, none, 0.785, 0.04).turn_rad, -M_PI / 2, 1e-12);
  // Not sharper than the corner angle: no corner.
  EXPECT_EQ(find_corner_ahead(kLeftCorner, at, none, 1.6, 0.04).vertex, 0u);
}

TEST(PathHandling, TheCornerTurnedAtLastAndEverythingBeforeItDoNotCountAgain) {
  // Two corners: (2,0) and (2,1).
  const std::vector<Point2> zigzag{{0, 0}, {1, 0}, {2, 0}, {2, 1}, {3, 1}};
  const PathProjection at = project_onto_path(zigzag, {0.5, 0.0});
  EXPECT_EQ(find_corner_ahead(zigzag, at, {1e300, 1e300}, 0.785, 0.04).vertex, 2u);
  EXPECT_EQ(find_corner_ahead(zigzag, at, {2, 0}, 0.785, 0.04).vertex, 3u);
  EXPECT_EQ(find_corner_ahead(zigzag, at, {2, 1}, 0.785, 0.04).vertex, 0u);
}

TEST(PathHandling, ARobotJustPastTheVertexStillHasTheCornerAhead) {
  // 2 cm up the second leg: nearest to it, but within reach of the vertex.
  const PathProjection at = project_onto_path(kLeftCorner, {2.0, 0.02});
  ASSERT_EQ(at.segment, 2u);
  const CornerAhead c = find_corner_ahead(kLeftCorner, at, {1e300, 1e300}, 0.785, 0.04);
  EXPECT_EQ(c.vertex, 2u);
  EXPECT_EQ(c.distance_m, 0.0);
  // Beyond reach it is behind.
  const PathProjection past = project_onto_path(kLeftCorner, {2.0, 0.06});
  EXPECT_EQ(find_corner_ahead(kLeftCorner, past, {1e300, 1e300}, 0.785, 0.04).vertex, 0u);
}

std::vector<Point2> circle_arc(double radius_m, double step_rad) {
  std::vector<Point2> arc;
  for (double a = -M_PI / 2; a < M_PI / 2; a += step_rad) {
    arc.push_back({radius_m * std::cos(a), radius_m + radius_m * std::sin(a)});
  }
  return arc;
}

TEST(PathHandling, LookaheadShortenedSoACurveIsCutByAtMostTheMaximum) {
  const std::vector<Point2> straight{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const PathProjection s = project_onto_path(straight, {0, 0});
  EXPECT_EQ(curve_limited_lookahead(straight, s, 0.6, 0, 0.05, 0.3), 0.6);
  // On a circle of radius R: L = √(2·R·cut).
  const auto arc = circle_arc(1.0, 0.05);
  const PathProjection a = project_onto_path(arc, {0, 0});
  EXPECT_NEAR(curve_limited_lookahead(arc, a, 0.6, 0, 0.05, 0.1), std::sqrt(2.0 * 1.0 * 0.05), 1e-3);
  // Never below the minimum.
  EXPECT_EQ(curve_limited_lookahead(arc, a, 0.6, 0, 0.05, 0.4), 0.4);
}

TEST(PathHandling, CurvesBeyondACornerDoNotShortenTheLookahead) {
  // Straight to a corner at (1,0), then a tight wiggle on the second leg.
  const std::vector<Point2> path{{0, 0}, {0.5, 0}, {1, 0}, {1, 0.1}, {1.05, 0.2}, {1, 0.3}};
  const PathProjection at = project_onto_path(path, {0.2, 0});
  EXPECT_EQ(curve_limited_lookahead(path, at, 0.9, 2, 0.05, 0.3), 0.9);
  EXPECT_LT(curve_limited_lookahead(path, at, 0.9, 0, 0.05, 0.3), 0.9);
}

TEST(PathHandling, CarrotByArcLengthAlongThePath) {
  const PathProjection at = project_onto_path(kLeftCorner, {1.5, 0.1});
  const Point2 c = carrot_at(kLeftCorner, at, CornerAhead{}, 0.8);
  EXPECT_NEAR(c.x, 2.0, 1e-12);
  EXPECT_NEAR(c.y, 0.3, 1e-12);
}

TEST(PathHandling, CarrotPastTheEndIsExtendedAlongTheLastSegment) {
  const PathProjection at = project_onto_path(kLeftCorner, {2.0, 0.8});
  const Point2 c = carrot_at(kLeftCorner, at, CornerAhead{}, 0.6);
  EXPECT_NEAR(c.x, 2.0, 1e-12);
  EXPECT_NEAR(c.y, 1.4, 1e-12);
}

TEST(PathHandling, CarrotPastACornerIsExtendedAlongTheSegmentIntoIt) {
  const PathProjection at = project_onto_path(kLeftCorner, {1.5, 0.0});
  const CornerAhead corner{2, 0.5, M_PI / 2};
  const Point2 c = carrot_at(kLeftCorner, at, corner, 0.8);
  EXPECT_NEAR(c.x, 2.3, 1e-12);
  EXPECT_NEAR(c.y, 0.0, 1e-12);
  // Short of the corner, on the path as usual.
  EXPECT_NEAR(carrot_at(kLeftCorner, at, corner, 0.3).x, 1.8, 1e-12);
}

TEST(PathHandling, RobotFrameAndPursuitCurvature) {
  const Point2 ahead = to_robot_frame({1.0, 1.0, M_PI / 2}, {1.0, 2.0});
  EXPECT_NEAR(ahead.x, 1.0, 1e-12);
  EXPECT_NEAR(ahead.y, 0.0, 1e-12);
  const Point2 left = to_robot_frame({1.0, 1.0, M_PI / 2}, {0.0, 1.0});
  EXPECT_NEAR(left.x, 0.0, 1e-12);
  EXPECT_NEAR(left.y, 1.0, 1e-12);
  // The arc tangent to the heading through (x, y): κ = 2·y / (x² + y²).
  EXPECT_EQ(pursuit_curvature_1pm({0.6, 0.0}), 0.0);
  EXPECT_NEAR(pursuit_curvature_1pm({0.6, 0.1}), 0.2 / 0.37, 1e-12);
  EXPECT_NEAR(pursuit_curvature_1pm({0.6, -0.1}), -0.2 / 0.37, 1e-12);
  EXPECT_EQ(pursuit_curvature_1pm({0.0, 0.0}), 0.0);  // a carrot on the robot
}

}  // namespace
}  // namespace swath::nav
