#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "formats/mcap/mcap.hpp"
#include "planner/eval/batch_smoother.hpp"
#include "planner/eval/coverage_eval.hpp"
#include "planner/eval/mission_log.hpp"

namespace swath::eval {
namespace {

// A 20 x 9 m field, A = the field, 10 east-west swaths 0.9 m apart (boustrophedon).
Route field_route() {
  Route r;
  r.robot.working_width_m = 1.0;
  r.boundary = {{-1, -1}, {21, -1}, {21, 9.5}, {-1, 9.5}};
  r.admissible = {PolygonWithHoles{{{0, 0}, {20, 0}, {20, 8.5}, {0, 8.5}}, {}}};
  for (int s = 0; s < 10; ++s) {
    const double y = 0.25 + 0.9 * s;
    const bool east = s % 2 == 0;
    Waypoint a{{east ? 0.0 : 20.0, y}, east ? 0.0 : M_PI, SegmentKind::swath, s > 0, false, 0};
    Waypoint b{{east ? 20.0 : 0.0, y}, east ? 0.0 : M_PI, SegmentKind::swath, true, false,
               static_cast<std::uint32_t>(s + 1)};
    if (s > 0) a.kind = SegmentKind::link;
    r.waypoints.push_back(a);
    r.waypoints.push_back(b);
  }
  return r;
}

// Drives the route's polyline at 0.4 m/s, 10 Hz, turning in place at the vertices.
std::vector<TrajPoint> drive(const Route& r, double lateral_offset_m = 0.0) {
  std::vector<TrajPoint> out;
  double t = 0.0;
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    const Point2 a = r.waypoints[i - 1].p, b = r.waypoints[i].p;
    const double len = distance(a, b), yaw = std::atan2(b.y - a.y, b.x - a.x);
    const Point2 left{-std::sin(yaw), std::cos(yaw)};
    const int steps = std::max(1, static_cast<int>(len / 0.04));
    for (int k = 0; k <= steps; ++k) {
      const Point2 p = a + (static_cast<double>(k) / steps) * (b - a) + lateral_offset_m * left;
      out.push_back({t, {p.x, p.y, yaw}, r.waypoints[i].tool_on});
      t += 0.1;
    }
  }
  return out;
}

TEST(CoverageEval, PerfectRunCoversThePlanAndOffsetsCost) {
  const Route r = field_route();
  const auto perfect = drive(r);
  const CoverageResult c = coverage_efficiency(r, perfect);
  EXPECT_NEAR(c.planned_area_m2, 20.0 * 8.5, 1.0);  // the swaths tile A exactly
  EXPECT_GT(c.eta_c, 0.995);
  EXPECT_LE(c.eta_c, 1.0);
  EXPECT_GT(c.error_bound_m2, 0.0);
  EXPECT_LT(c.error_bound_m2, 0.05 * c.planned_area_m2);
  EXPECT_NEAR(c.executed_length_m, 10 * 20.0 + 9 * 0.9, 0.5);
  // 0.3 m to the left on every pass: the band moves off the field on the first and last
  // pass, and the 0.1 m overlap no longer closes the gaps: ~ 1 - 0.2/0.9 of the plan.
  const CoverageResult shifted = coverage_efficiency(r, drive(r, 0.3));
  EXPECT_LT(shifted.eta_c, 0.9);
  EXPECT_GT(shifted.eta_c, 0.7);
  // The picture: green where executed over planned, red where a planned strip was missed.
  const auto png = std::filesystem::temp_directory_path() / "swath_eval_coverage_test.png";
  const auto shifted_run = drive(r, 0.3);
  write_coverage_png(png, r, shifted_run, 400);
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  int green = 0, red = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      green += p[0] == 80 && p[1] == 180 && p[2] == 60;
      red += p[0] == 60 && p[1] == 60 && p[2] == 230;
    }
  EXPECT_GT(green, 2 * red);  // strips of 0.2 m missed per 0.9 m pass
  EXPECT_GT(red, 0);
  std::filesystem::remove(png);
  // Tool off everywhere: nothing swept.
  auto off = perfect;
  for (auto& p : off) p.tool_on = false;
  EXPECT_EQ(coverage_efficiency(r, off).eta_c, 0.0);
}

// A log like the simulator's: true motion, encoders with a 3 % radius and 4 % track error,
// GNSS fixes with correlated noise, a float stretch, a multipath jump that claims "fixed" and
// an outage; dual-antenna yaw.
struct Synthetic {
  MissionLog log;
  std::vector<TrajPoint> truth;
};

Synthetic synthesize(const Route& r) {
  Synthetic s;
  s.truth = drive(r);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double radius_scale = 1.03, track_true = 0.52, lever = -0.30;
  double left = 0.0, right = 0.0;
  Point2 noise{0, 0};
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    const TrajPoint& p = s.truth[k];
    if (k > 0) {
      const TrajPoint& q = s.truth[k - 1];
      const double ds = distance(p.pose.position(), q.pose.position());
      const double dth = wrap_angle_rad(p.pose.yaw_rad - q.pose.yaw_rad);
      // Wheel travel as the encoders report it (configured radius: true / scale).
      left += (ds - 0.5 * track_true * dth) / radius_scale + 0.0005 * n01(rng);
      right += (ds + 0.5 * track_true * dth) / radius_scale + 0.0005 * n01(rng);
    }
    s.log.odom.push_back({p.t_s, left, right, p.tool_on});
    s.log.truth.push_back(p);
    const double t = p.t_s;
    noise = 0.98 * noise + 0.2 * Point2{n01(rng), n01(rng)};
    if (t > 100 && t < 120) continue;  // outage
    int q = 4;
    double sigma = 0.015;
    Point2 err = 0.015 * noise;
    if (t > 200 && t < 215) {
      q = 5;
      sigma = 0.2;
      err = 0.2 * noise;
    }
    if (t > 300 && t < 304) err = err + Point2{0.6, -0.5};  // multipath, still fixed
    const Point2 master = p.pose.position() + lever * Point2{std::cos(p.pose.yaw_rad), std::sin(p.pose.yaw_rad)};
    s.log.gnss.push_back({t, master + err, q, sigma});
    if (k % 2 == 0)
      s.log.heading.push_back({t, wrap_angle_rad(p.pose.yaw_rad + 0.005 * n01(rng)), 0.005});
  }
  return s;
}

double rmse(const std::vector<TrajPoint>& a, const std::vector<TrajPoint>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = distance(a[i].pose.position(), b[i].pose.position());
    s += e * e;
  }
  return std::sqrt(s / a.size());
}

TEST(BatchSmoother, RecoversTheTrajectoryAndTheOdometryCalibration) {
  const Route r = field_route();
  Synthetic s = synthesize(r);
  SmootherOptions o;
  o.track_m = 0.50;
  const SmootherResult res = smooth_trajectory(s.log, o);
  ASSERT_EQ(res.trajectory.size(), s.truth.size());
  EXPECT_NEAR(res.distance_scale, 1.03, 0.01);
  // Rotation scale is seen only in the turns, under a yaw fix every 0.2 s: loosely.
  EXPECT_NEAR(res.rotation_scale, 1.03 * 0.50 / 0.52, 0.04);
  EXPECT_LT(rmse(res.trajectory, s.truth), 0.03);
  // The multipath jump (0.8 m, "fixed") is rejected and the outage bridged.
  for (std::size_t k = 0; k < s.truth.size(); ++k) {
    const double e = distance(res.trajectory[k].pose.position(), s.truth[k].pose.position());
    ASSERT_LT(e, 0.15) << "t = " << s.truth[k].t_s;  // float stretch: 20 cm correlated noise
    if (s.truth[k].t_s > 299 && s.truth[k].t_s < 305) {
      ASSERT_LT(e, 0.05) << "multipath at " << s.truth[k].t_s;
    }
  }
  const CoverageResult c = coverage_efficiency(r, res.trajectory);
  EXPECT_GT(c.eta_c, 0.97);
}

TEST(MissionLog, ReadsTheTopicsBackFromMcap) {
  const auto path = std::filesystem::temp_directory_path() / "swath_eval_log_test.mcap";
  {
    mcap::Writer w;
    ASSERT_TRUE(w.open(path));
    w.write_json("/truth/pose", 1.0, R"({"x":1,"y":2,"yaw":0.5,"tool":true})");
    w.write_json("/sensors/gnss", 1.0, R"({"x":1.1,"y":2.1,"q":4,"sigma":0.02})");
    w.write_json("/sensors/odom", 1.0, R"({"left_m":3,"right_m":4,"tool":true})");
    w.write_json("/sensors/heading", 1.0, R"({"yaw":0.4,"sigma":0.01})");
    w.write_json("/other", 1.0, R"({"ignored":true})");
    ASSERT_TRUE(w.close());
  }
  const MissionLog log = read_mission_log(path);
  ASSERT_EQ(log.truth.size(), 1u);
  EXPECT_TRUE(log.truth[0].tool_on);
  EXPECT_DOUBLE_EQ(log.gnss[0].p.x, 1.1);
  EXPECT_EQ(log.gnss[0].quality, 4);
  EXPECT_DOUBLE_EQ(log.odom[0].right_m, 4.0);
  EXPECT_DOUBLE_EQ(log.heading[0].yaw_rad, 0.4);
  {
    mcap::Writer w;
    ASSERT_TRUE(w.open(path));
    w.write_json("/sensors/gnss", 1.0, R"({"x":1.1})");
    ASSERT_TRUE(w.close());
  }
  try {
    read_mission_log(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/sensors/gnss"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace swath::eval
