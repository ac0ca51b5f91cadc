#include "executor/control/regulated_pure_pursuit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace swath::nav {
namespace {

const InflationParams kInfl;

Costmap2D free_map() { return Costmap2D(400, 400, 0.05, {-10.0, -10.0}, 0); }

std::vector<Point2> line(Point2 a, Point2 b, double step = 0.1) {
  std::vector<Point2> p;
  const double len = distance(a, b);
  for (double s = 0.0; s < len; s += step) p.push_back(a + (s / len) * (b - a));
  p.push_back(b);
  return p;
}

// Drives the controller until it settles at its steady command (acceleration limits ramp).
ControlCommand settle(RegulatedPurePursuit& rpp, const Pose2& pose, const PathToFollow& path,
                      const Costmap2D& m, int cycles = 40) {
  ControlCommand c;
  double t = 0.0;
  for (int i = 0; i < cycles; ++i, t += 0.05) c = rpp.compute(t, pose, c.v_mps, path, m);
  return c;
}

TEST(Rpp, StraightPathFullSpeedZeroTurn) {
  RegulatedPurePursuit rpp({}, kInfl);
  const auto path = line({0, 0}, {5, 0});
  const auto m = free_map();
  const ControlCommand c = settle(rpp, {0, 0, 0}, {path, false}, m);
  EXPECT_EQ(c.status, ControlStatus::following);
  EXPECT_NEAR(c.v_mps, 0.4, 1e-9);
  EXPECT_NEAR(c.w_radps, 0.0, 1e-9);
  EXPECT_NEAR(c.lookahead_m, 0.6, 1e-9);  // 0.4 m/s · 1.5 s
}

TEST(Rpp, CurvatureOfTheCarrotAndWEqualsVKappa) {
  RegulatedPurePursuit rpp({}, kInfl);
  const auto m = free_map();
  // Robot 0.1 m to the right of a straight path along x: the carrot lies on the path at arc
  // length L from the nearest point, (L, 0.1) in the robot frame.
  const auto path = line({0, 0}, {5, 0});
  const ControlCommand c = settle(rpp, {0.0, -0.1, 0.0}, {path, false}, m);
  const double L = c.lookahead_m;
  EXPECT_NEAR(c.curvature_1pm, 2 * 0.1 / (L * L + 0.01), 1e-9);
  EXPECT_NEAR(c.w_radps, c.v_mps * c.curvature_1pm, 1e-6);
  EXPECT_GT(c.w_radps, 0.0);  // turns left, towards the path
}

TEST(Rpp, CurvatureRegulationBelowMinRadius) {
  RppParams p;
  RegulatedPurePursuit rpp(p, kInfl);
  const auto m = free_map();
  // A circle of radius 0.5 m: the robot on it heading along it.
  std::vector<Point2> arc;
  for (double a = -M_PI / 2; a < M_PI / 2; a += 0.02) arc.push_back({0.5 * std::cos(a), 0.5 + 0.5 * std::sin(a)});
  const ControlCommand c = settle(rpp, {0.0, 0.0, 0.0}, {arc, false}, m);
  ASSERT_EQ(c.status, ControlStatus::following);
  const double R = 1.0 / std::abs(c.curvature_1pm);
  EXPECT_NEAR(R, 0.5, 0.05);
  EXPECT_NEAR(c.v_mps, std::max(0.4 * R / 0.9, p.regulated_linear_scaling_min_speed_mps), 0.01);
  EXPECT_LT(c.v_mps, 0.3);
}

TEST(Rpp, ProximityRegulationSlowsNearObstacles) {
  RegulatedPurePursuit rpp({}, kInfl);
  auto m = free_map();
  const auto path = line({0, 0}, {5, 0});
  // The robot's cell carries the cost of an obstacle 0.64 m away.
  const std::uint8_t c064 = inflation_cost(0.64, kInfl);
  ASSERT_GT(c064, 0);
  m.set_cost(m.world_to_cell({0.0, 0.0}), c064);
  const ControlCommand c = settle(rpp, {0, 0, 0}, {path, false}, m);
  const double d = distance_from_cost(c064, kInfl);
  EXPECT_NEAR(c.v_mps, 0.4 * d / 0.75, 1e-6);
}

TEST(Rpp, ApproachScalingNearTheFinalGoalOnly) {
  RegulatedPurePursuit a({}, kInfl), b({}, kInfl);
  const auto m = free_map();
  const auto path = line({0, 0}, {0.3, 0});
  const ControlCommand final_goal = settle(a, {0, 0, 0}, {path, true}, m);
  const ControlCommand not_final = settle(b, {0, 0, 0}, {path, false}, m);
  EXPECT_NEAR(final_goal.v_mps, 0.4 * 0.3 / 0.6, 1e-6);
  EXPECT_NEAR(not_final.v_mps, 0.4, 1e-6);
  // The carrot is extended past the end, never behind or on top of the robot (#4266, #3081).
  EXPECT_GT(final_goal.carrot.x, 0.3);
  EXPECT_NEAR(final_goal.curvature_1pm, 0.0, 1e-9);
}

TEST(Rpp, RotatesInPlaceWithHysteresisAndNoOvershoot) {
  RppParams p;
  RegulatedPurePursuit rpp(p, kInfl);
  const auto m = free_map();
  const auto path = line({0, 0}, {0, 5});  // 90° to the left
  Pose2 pose{0, 0, 0};
  double t = 0.0, w = 0.0, max_w = 0.0;
  bool drove = false;
  for (int i = 0; i < 100 && !drove; ++i, t += 0.05) {
    const ControlCommand c = rpp.compute(t, pose, 0.0, {path, false}, m);
    if (c.status == ControlStatus::following) {
      drove = true;
      break;
    }
    ASSERT_EQ(c.status, ControlStatus::rotating);
    EXPECT_EQ(c.v_mps, 0.0);
    EXPECT_LE(std::abs(c.w_radps - w), p.max_angular_accel_radps2 * 0.05 + 1e-9);
    w = c.w_radps;
    max_w = std::max(max_w, w);
    pose.yaw_rad += w * 0.05;
  }
  ASSERT_TRUE(drove);
  EXPECT_LE(max_w, p.rotate_to_heading_angular_vel_radps + 1e-9);
  // Stopped turning below the stop angle, without overshooting the path direction.
  const double err = M_PI / 2 - pose.yaw_rad;
  EXPECT_GT(err, -0.05);
  EXPECT_LT(err, p.rotate_to_heading_stop_angle_rad + 0.05);
}

TEST(Rpp, LookaheadShortensOnTightCurves) {
  RppParams p;
  const auto m = free_map();
  std::vector<Point2> arc;
  const double R = 1.0;
  for (double a = -M_PI / 2; a < M_PI / 2; a += 0.05) arc.push_back({R * std::cos(a), R + R * std::sin(a)});
  RegulatedPurePursuit rpp(p, kInfl);
  const ControlCommand c = settle(rpp, {0.0, 0.0, 0.0}, {arc, false}, m);
  EXPECT_NEAR(c.lookahead_m, std::sqrt(2.0 * R * p.max_corner_cut_m), 0.02);
  EXPECT_LT(c.lookahead_m, std::abs(c.v_mps) * p.lookahead_time_s);
}

TEST(Rpp, AccelerationLimits) {
  RppParams p;
  RegulatedPurePursuit rpp(p, kInfl);
  const auto m = free_map();
  const auto path = line({0, 0}, {5, 0});
  const ControlCommand c0 = rpp.compute(0.0, {0, 0, 0}, 0.0, {path, false}, m);
  const ControlCommand c1 = rpp.compute(0.05, {0, 0, 0}, c0.v_mps, {path, false}, m);
  EXPECT_NEAR(c0.v_mps, p.max_linear_accel_mps2 * 0.05, 1e-9);
  EXPECT_NEAR(c1.v_mps, 2 * p.max_linear_accel_mps2 * 0.05, 1e-9);
}

TEST(Rpp, BrakesToAnObstacleOnThePathAndStopsBeforeIt) {
  RppParams p;
  RegulatedPurePursuit rpp(p, kInfl);
  auto m = free_map();
  for (int y = -3; y <= 3; ++y) m.set_cost(m.world_to_cell({2.0, y * 0.05}), kCostInscribed);
  const auto path = line({0, 0}, {5, 0});
  Pose2 pose{0, 0, 0};
  double t = 0.0, v = 0.0;
  ControlCommand c;
  for (int i = 0; i < 400; ++i, t += 0.05) {
    c = rpp.compute(t, pose, v, {path, false}, m);
    v = c.v_mps;
    pose.x_m += v * 0.05;
    ASSERT_NE(c.status, ControlStatus::collision_ahead) << pose.x_m;
  }
  EXPECT_EQ(c.status, ControlStatus::obstacle_stop);
  EXPECT_EQ(c.v_mps, 0.0);
  // Stopped with the margin kept, and not creeping closer (#5595).
  // The first blocked cell starts at x = 2.0; path sampling is one cell (0.05 m).
  EXPECT_NEAR(pose.x_m, 2.0 - p.obstacle_stop_margin_m, 0.06);
}

TEST(Rpp, CollisionAheadOnTheCommandedArcOnly) {
  RegulatedPurePursuit rpp({}, kInfl);
  auto m = free_map();
  // The path turns left early; an obstacle sits straight ahead beyond the carrot: no stall.
  std::vector<Point2> path = line({0, 0}, {0.3, 0});
  for (const Point2& q : line({0.3, 0}, {0.3, 3})) path.push_back(q);
  m.set_cost(m.world_to_cell({1.0, 0.0}), kCostLethal);
  const ControlCommand ok = rpp.compute(0.0, {0, 0, 0.6}, 0.3, {path, false}, m);
  EXPECT_NE(ok.status, ControlStatus::collision_ahead);
  // A wall across the arc towards the regulated carrot (0.6 m) but not across the path
  // (y = 0): the shortest lookahead turns in before it.
  const auto straight = line({0, 0}, {5, 0});
  {
    RegulatedPurePursuit r({}, kInfl);
    auto mw = free_map();
    for (double y = 0.075; y < 0.5; y += 0.05) mw.set_cost(mw.world_to_cell({0.325, y}), kCostInscribed);
    const ControlCommand c = r.compute(0.0, {0, 0.15, 0.0}, 0.4, {straight, false}, mw);
    EXPECT_EQ(c.status, ControlStatus::following);
    EXPECT_NEAR(c.lookahead_m, RppParams{}.min_lookahead_m, 1e-12);
  }
  // Closer, so that every arc towards the path meets it while the path is clear: stop at
  // once and turn in place towards the carrot (a round footprint sweeps nothing new).
  RegulatedPurePursuit rpp2({}, kInfl);
  auto m2 = free_map();
  for (double y = 0.075; y < 0.5; y += 0.05) m2.set_cost(m2.world_to_cell({0.175, y}), kCostInscribed);
  const ControlCommand turn = rpp2.compute(0.0, {0, 0.15, 0.0}, 0.4, {straight, false}, m2);
  EXPECT_EQ(turn.status, ControlStatus::rotating);
  EXPECT_EQ(turn.v_mps, 0.0);
  EXPECT_LT(turn.w_radps, 0.0);  // towards the path at y = 0
  // Facing the carrot already, with an obstacle on that line (off the path): nothing to turn
  // towards, a stop. One lookahead only, so there is one carrot.
  RppParams one;
  one.min_lookahead_m = one.max_lookahead_m = 0.6;
  const Pose2 off{0, 0.25, 0.0};
  const Point2 c = RegulatedPurePursuit(one, kInfl).compute(0.0, off, 0.4, {straight, false}, free_map()).carrot;
  const Pose2 facing_pose{off.x_m, off.y_m, std::atan2(c.y - off.y_m, c.x - off.x_m)};
  auto m3 = free_map();
  const Point2 ahead = off.position() + (0.2 / distance(c, off.position())) * (c - off.position());
  m3.set_cost(m3.world_to_cell(ahead), kCostInscribed);
  const ControlCommand facing = RegulatedPurePursuit(one, kInfl).compute(0.0, facing_pose, 0.4, {straight, false}, m3);
  EXPECT_EQ(facing.status, ControlStatus::collision_ahead);
  EXPECT_EQ(facing.v_mps, 0.0);
}


// Drives a unicycle along `path` with the controller until it is at the path's end.
struct Drive {
  std::vector<Pose2> poses;
  std::vector<ControlCommand> cmds;
};
Drive drive(RegulatedPurePursuit& rpp, Pose2 pose, const PathToFollow& path, const Costmap2D& m, int cycles) {
  Drive d;
  double t = 0.0, v = 0.0;
  for (int i = 0; i < cycles; ++i, t += 0.05) {
    const ControlCommand c = rpp.compute(t, pose, v, path, m);
    v = c.v_mps;
    // Exact unicycle arc over the cycle.
    if (std::abs(c.w_radps) < 1e-9) {
      pose.x_m += v * 0.05 * std::cos(pose.yaw_rad);
      pose.y_m += v * 0.05 * std::sin(pose.yaw_rad);
    } else {
      const double r = v / c.w_radps, y1 = pose.yaw_rad + c.w_radps * 0.05;
      pose.x_m += r * (std::sin(y1) - std::sin(pose.yaw_rad));
      pose.y_m -= r * (std::cos(y1) - std::cos(pose.yaw_rad));
      pose.yaw_rad = y1;
    }
    d.poses.push_back(pose);
    d.cmds.push_back(c);
  }
  return d;
}

std::vector<Point2> corner_path() {
  auto p = line({0, 0}, {2, 0}, 0.5);
  for (const Point2& q : line({2, 0}, {2, 2}, 0.5)) {
    if (distance(q, p.back()) > 1e-9) p.push_back(q);
  }
  return p;
}

TEST(Rpp, CornerCarrotClampedAtTheVertexStopOnItTurnInPlaceGoOn) {
  RppParams prm;
  prm.corner_turn_radius_m = 0.0;
  RegulatedPurePursuit rpp(prm, kInfl);
  const auto m = free_map();
  const auto path = corner_path();
  const PathToFollow follow{path, false, false, true};
  const Drive d = drive(rpp, {0, 0, 0}, follow, m, 300);
  double closest = 1e9, max_off = 0.0;
  bool turned_in_place = false, went_on = false;
  for (std::size_t i = 0; i < d.poses.size(); ++i) {
    const Pose2& p = d.poses[i];
    const ControlCommand& c = d.cmds[i];
    closest = std::min(closest, distance(p.position(), {2.0, 0.0}));
    // Never rounds the corner: on the first leg (y ≈ 0) or on the second (x ≈ 2).
    max_off = std::max(max_off, std::min(std::abs(p.y_m), std::abs(p.x_m - 2.0)));
    if (c.status == ControlStatus::rotating) {
      turned_in_place = true;
      EXPECT_LE(c.v_mps, std::sqrt(2.0 * prm.max_linear_decel_mps2 * prm.corner_reach_m) + 1e-9);
    }
    // Until it turns, the carrot never leaves the first leg's line.
    if (!turned_in_place) {
      EXPECT_NEAR(c.carrot.y, 0.0, 1e-9) << i;
    }
    went_on = p.y_m > 1.5;
    if (went_on) break;  // (the path ends at y = 2)
  }
  EXPECT_LT(closest, 0.03);
  EXPECT_LT(max_off, 0.01);
  EXPECT_TRUE(turned_in_place);
  ASSERT_TRUE(went_on);
  // Left the vertex along the second leg's heading.
  EXPECT_NEAR(d.poses.back().x_m, 2.0, 0.01);
}

TEST(Rpp, CornerBrakesLateAtTheDecelerationLimit) {
  RppParams prm;
  prm.corner_turn_radius_m = 0.0;
  RegulatedPurePursuit rpp(prm, kInfl);
  const auto m = free_map();
  const auto path = corner_path();
  const Drive d = drive(rpp, {0, 0, 0}, {path, false, false, true}, m, 200);
  for (std::size_t i = 0; i < d.poses.size(); ++i) {
    const double before = 2.0 - d.poses[i].x_m;
    if (d.poses[i].y_m > 0.01 || before < 0.0) break;
    // Full speed until the braking distance, then v ≤ √(2·a·s) to the vertex.
    if (i > 20 && before > 0.1) {
      EXPECT_NEAR(d.cmds[i].v_mps, prm.desired_linear_vel_mps, 1e-9) << i;
    }
    EXPECT_LE(d.cmds[i].v_mps, std::sqrt(2.0 * prm.max_linear_decel_mps2 * (before + 0.02)) + 1e-9) << i;
  }
}

TEST(Rpp, GentleVerticesAndPathsWithoutCornerStopsAreNotStoppedAt) {
  const auto m = free_map();
  // A 30° bend is followed at speed.
  std::vector<Point2> bend = line({0, 0}, {2, 0}, 0.5);
  for (const Point2& q : line({2, 0}, {2 + 2 * std::cos(0.52), 2 * std::sin(0.52)}, 0.5)) {
    if (distance(q, bend.back()) > 1e-9) bend.push_back(q);
  }
  RegulatedPurePursuit a({}, kInfl);
  const Drive gentle = drive(a, {0, 0, 0}, {bend, false, false, true}, m, 120);
  // A sharp corner on a path that does not ask for corner stops is rounded as before.
  RegulatedPurePursuit b({}, kInfl);
  const auto path = corner_path();
  const Drive rounded = drive(b, {0, 0, 0}, {path, false}, m, 120);
  double min_v_gentle = 1e9, closest_rounded = 1e9;
  for (std::size_t i = 20; i < gentle.cmds.size(); ++i) min_v_gentle = std::min(min_v_gentle, gentle.cmds[i].v_mps);
  for (const Pose2& p : rounded.poses) closest_rounded = std::min(closest_rounded, distance(p.position(), {2.0, 0.0}));
  EXPECT_GT(min_v_gentle, 0.3);
  EXPECT_GT(closest_rounded, 0.05);
}


TEST(Rpp, CornerArcTurnKeepsSpeedAndCutsTheVertexByItsFillet) {
  RppParams prm;
  prm.corner_turn_radius_m = 0.13;
  prm.rotate_to_heading_angular_vel_radps = prm.max_angular_vel_radps = 3.0;
  prm.max_angular_accel_radps2 = 4.5;
  RegulatedPurePursuit rpp(prm, kInfl);
  const auto m = free_map();
  const auto path = corner_path();
  const Drive d = drive(rpp, {0, 0, 0}, {path, false, false, true}, m, 300);
  double closest = 1e9, min_v = 1e9;
  bool went_on = false;
  for (std::size_t i = 40; i < d.poses.size(); ++i) {
    closest = std::min(closest, distance(d.poses[i].position(), {2.0, 0.0}));
    min_v = std::min(min_v, d.cmds[i].v_mps);
    if (d.poses[i].y_m > 1.0) {
      went_on = true;
      EXPECT_NEAR(d.poses[i].x_m, 2.0, 0.02);  // back on the second leg
      break;
    }
  }
  ASSERT_TRUE(went_on);
  // Through the corner at the arc's speed (0.39 m/s), not onto the vertex: the fillet,
  // r·(√2 − 1) = 5.4 cm, plus what the turning rate's build-up at 4.5 rad/s² adds.
  EXPECT_GT(min_v, 0.3);
  EXPECT_GT(closest, 0.13 * (std::sqrt(2.0) - 1.0) - 0.01);
  EXPECT_LT(closest, 0.12);
}

// The default corner: an arc driven at (nearly) the nominal speed, entered at its tangent point
// so the first leg (a swath's end) is driven straight to there.
TEST(Rpp, DefaultCornerArcKeepsNominalSpeedAndDrivesTheLegToTheTangentPoint) {
  const RppParams prm;
  ASSERT_GT(prm.corner_turn_radius_m, 0.0);
  RegulatedPurePursuit rpp(prm, kInfl);
  const auto m = free_map();
  const auto path = corner_path();
  const Drive d = drive(rpp, {0, 0, 0}, {path, false, false, true}, m, 300);
  const double r = prm.corner_turn_radius_m;
  double min_v = 1e9, max_off_before_tangent = 0.0, closest = 1e9;
  bool went_on = false;
  for (std::size_t i = 0; i < d.poses.size(); ++i) {
    const Pose2& p = d.poses[i];
    if (p.x_m > 0.5) min_v = std::min(min_v, d.cmds[i].v_mps);  // after the start-up ramp
    if (p.x_m <= 2.0 - r) max_off_before_tangent = std::max(max_off_before_tangent, std::abs(p.y_m));
    closest = std::min(closest, distance(p.position(), {2.0, 0.0}));
    if (p.y_m > 1.0) {
      went_on = true;
      EXPECT_NEAR(p.x_m, 2.0, 0.02);
      EXPECT_NEAR(p.yaw_rad, 0.5 * M_PI, 0.05);
      break;
    }
  }
  ASSERT_TRUE(went_on);
  EXPECT_GE(min_v, 0.9 * prm.desired_linear_vel_mps);
  EXPECT_LT(max_off_before_tangent, 0.01);
  // Not onto the vertex (that would need a stop), but no wider than the fillet and the
  // turning rate's build-up add.
  EXPECT_GT(closest, r * (std::sqrt(2.0) - 1.0) - 0.01);
  EXPECT_LT(closest, r * (std::sqrt(2.0) - 1.0) + 0.05);
}

// Sharper than corner_arc_max_angle_rad: a smaller arc that cuts the vertex no more than the
// full radius does at that limit (not a stop); a near-reversal is turned in place.
TEST(Rpp, CornerSharperThanTheArcLimitGetsASmallerArcAndANearReversalATurnInPlace) {
  RppParams prm;
  prm.corner_turn_radius_m = 0.13;
  const double cut_m = prm.corner_turn_radius_m * (1.0 / std::cos(0.5 * prm.corner_arc_max_angle_rad) - 1.0);
  const auto m = free_map();
  auto sharp = [](double turn_rad) {
    auto path = line({0, 0}, {2, 0}, 0.5);
    for (const Point2& q : line({2, 0}, {2 + 2 * std::cos(turn_rad), 2 * std::sin(turn_rad)}, 0.5)) {
      if (distance(q, path.back()) > 1e-9) path.push_back(q);
    }
    return path;
  };
  {
    RegulatedPurePursuit rpp(prm, kInfl);
    const auto path = sharp(140.0 * M_PI / 180.0);
    const Drive d = drive(rpp, {0, 0, 0}, {path, false, false, true}, m, 300);
    double closest = 1e9, min_v = 1e9;
    bool went_on = false;
    for (std::size_t i = 0; i < d.poses.size(); ++i) {
      const Pose2& p = d.poses[i];
      closest = std::min(closest, distance(p.position(), {2.0, 0.0}));
      if (p.x_m > 0.5) min_v = std::min(min_v, d.cmds[i].v_mps);
      if (p.y_m > 0.4) {
        went_on = true;
        break;
      }
    }
    ASSERT_TRUE(went_on);
    EXPECT_GT(min_v, 0.02);  // never stopped
    EXPECT_GT(closest, 0.5 * cut_m);
    EXPECT_LT(closest, cut_m + 0.05);  // plus what the turning rate's build-up adds
  }
  {
    RegulatedPurePursuit rpp(prm, kInfl);
    const auto path = sharp(160.0 * M_PI / 180.0);
    const Drive d = drive(rpp, {0, 0, 0}, {path, false, false, true}, m, 300);
    double closest = 1e9;
    for (const Pose2& p : d.poses) closest = std::min(closest, distance(p.position(), {2.0, 0.0}));
    EXPECT_LT(closest, 0.03);
  }
}

}  // namespace
}  // namespace swath::nav
