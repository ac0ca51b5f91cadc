// The page's mission layers from a mission log written with the project's MCAP writer: the
// planned ground a trajectory leaves unswept lies where the plan swept and the robot did not,
// with the evaluation's area; the replay keeps every tool change through decimation and turns
// /mission/state into safety stops with their times, place and faults.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "formats/mcap/mcap.hpp"
#include "planner/serve/mission_view.hpp"

namespace swath::serve {
namespace {

namespace fs = std::filesystem;

// A 10 x 2 m field, two swaths at y 0.5 and 1.4 (1 m wide), joined at the east end.
Route two_swaths() {
  Route r;
  r.robot.working_width_m = 1.0;
  r.boundary = {{0, 0}, {10, 0}, {10, 2}, {0, 2}};
  r.admissible = {PolygonWithHoles{r.boundary, {}}};
  auto wp = [](double x, double y, SegmentKind k, bool tool, std::uint32_t id) {
    Waypoint w;
    w.p = {x, y};
    w.kind = k;
    w.tool_on = tool;
    w.swath_id = id;
    return w;
  };
  r.waypoints = {wp(0, 0.5, SegmentKind::transit, false, 0), wp(10, 0.5, SegmentKind::swath, true, 1),
                 wp(10, 1.4, SegmentKind::link, true, 0), wp(0, 1.4, SegmentKind::swath, true, 2)};
  return r;
}

std::string pose(double x, double y, double yaw, bool tool) {
  char buf[128];
  std::snprintf(buf, sizeof buf, R"({"x":%.4f,"y":%.4f,"yaw":%.4f,"tool":%s})", x, y, yaw, tool ? "true" : "false");
  return buf;
}

class MissionView : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/swath-serve-mission-XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    file_ = dir_ / "mission.mcap";
    mcap::Writer w;
    ASSERT_TRUE(w.open(file_));
    // Swath 1 driven with the tool on at 0.4 m/s (10 Hz), then the tool off on swath 2; a
    // safety stop from t = 5 to 7 s at x = 2.
    double t = 0;
    w.write_json("/mission/state", t, R"({"state":"navigating","faults":""})");
    for (int k = 0; k <= 250; ++k, t += 0.1) {
      const double x = 0.04 * k;
      if (k == 50) w.write_json("/mission/state", t, R"({"state":"safety_stop","faults":"localization, lidar_stale"})");
      if (k == 70) w.write_json("/mission/state", t, R"({"state":"navigating","faults":""})");
      w.write_json("/truth/pose", t, pose(x, 0.5, 0.0, true));
      w.write_json("/sim/estimate", t, pose(x + 0.02, 0.5, 0.0, true));
    }
    for (int k = 0; k <= 250; ++k, t += 0.1) w.write_json("/truth/pose", t, pose(10 - 0.04 * k, 1.4, M_PI, false));
    ASSERT_TRUE(w.close()) << w.error();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, file_;
};

TEST_F(MissionView, UnsweptGroundIsThePlannedSwathTheRobotDroveWithTheToolOff) {
  const nlohmann::json u = unswept_ground(two_swaths(), file_, 0.05);
  // Swath 2's band y 0.9-1.9 minus swath 1's 0-1.0 swept: 0.9 m x 10 m (the link, not driven,
  // sweeps x 9.5-10 of the same band). Raster error: a 5 cm row at each edge of the band.
  EXPECT_NEAR(u["area_m2"].get<double>(), 0.9 * 10.0, 2 * 0.05 * 10.0) << u.dump().substr(0, 400);
  ASSERT_FALSE(u["polygons"].empty());
  for (const auto& q : u["polygons"]) {
    for (const auto& p : q) {
      EXPECT_GE(p[1].get<double>(), 1.0 - 0.051) << q.dump();
      EXPECT_LE(p[1].get<double>(), 1.9 + 0.051) << q.dump();
      EXPECT_GE(p[0].get<double>(), -0.05) << q.dump();
      EXPECT_LE(p[0].get<double>(), 10.05) << q.dump();
    }
  }
  // Merged rows: far fewer rectangles than the 18 rows of 5 cm the band spans.
  EXPECT_LE(u["polygons"].size(), 4u);
}

TEST_F(MissionView, ReplayKeepsToolChangesAndMarksSafetyStops) {
  const nlohmann::json r = mission_replay(file_, 20);
  EXPECT_NEAR(r["duration_s"].get<double>(), 50.1, 1e-6);
  const auto& truth = r["truth"];
  EXPECT_LE(truth.size(), 24u);  // 20 samples plus the kept tool change and the last one
  bool saw_change = false;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    if (truth[i][4] != truth[i - 1][4]) {
      saw_change = true;
      EXPECT_NEAR(truth[i][0].get<double>(), 25.1, 1e-6) << "the tool change is not the first tool-off sample";
    }
  }
  EXPECT_TRUE(saw_change);
  EXPECT_NEAR(r["estimate"][0][1].get<double>() - truth[0][1].get<double>(), 0.02, 1e-9);
  ASSERT_EQ(r["stops"].size(), 1u);
  const auto& s = r["stops"][0];
  EXPECT_NEAR(s["t0_s"].get<double>(), 5.0, 1e-6);
  EXPECT_NEAR(s["t1_s"].get<double>(), 7.0, 1e-6);
  EXPECT_NEAR(s["x"].get<double>(), 2.0, 1e-6);
  EXPECT_EQ(s["faults"], "localization, lidar_stale");
}

TEST(MissionViewErrors, ADamagedLogIsAnErrorNamingTheFile) {
  char tmpl[] = "/tmp/swath-serve-bad-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const fs::path f = dir / "mission.mcap";
  std::FILE* out = std::fopen(f.c_str(), "wb");
  std::fputs("\x89MCAP0\r\nnot a log", out);
  std::fclose(out);
  try {
    mission_replay(f);
    ADD_FAILURE() << "a damaged log was read";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swath::serve
