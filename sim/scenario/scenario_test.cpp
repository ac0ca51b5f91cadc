#include "sim/scenario/scenario.hpp"

#include <gtest/gtest.h>

namespace swath::sim {
namespace {

TEST(Scenario, ParsesEveryPart) {
  auto s = parse_scenario(R"(
name = "crossing"
seed = 7
time_limit_s = 600
initial_soc = 0.5
charge_current_a = 40
[vehicle]
wheel_radius_error = 0.02
[gnss]
fixed_sigma_m = 0.03
[expect]
complete = false
min_eta_c = 0.9
max_safety_stop_s = 12.5
min_battery_returns = 2
[[box]]
at_route = 0.4
offset = [0.0, 0.5]
length_m = 1.2
width_m = 0.8
yaw_deg = 90
appear_s = 10
disappear_s = 200
[[box]]
x = 3.0
y = -2.0
[[pedestrian]]
path = [[0.0, 0.0], [5.0, 0.0]]
speed_mps = 1.2
[[pedestrian]]
path_route = [0.1, 0.2]
loop = false
[[fault]]
kind = "gnss_outage"
start_s = 60
end_s = 75
[[fault]]
kind = "can_frame_loss"
start_s = 100
end_s = 110
value = 0.3
)", "t.toml");
  ASSERT_TRUE(s) << s.error();
  EXPECT_EQ(s->name, "crossing");
  EXPECT_EQ(s->seed, 7u);
  EXPECT_DOUBLE_EQ(s->initial_soc, 0.5);
  EXPECT_DOUBLE_EQ(s->charge_current_a, 40.0);
  EXPECT_DOUBLE_EQ(s->vehicle.wheel_radius_error, 0.02);
  EXPECT_DOUBLE_EQ(s->vehicle.track_error, 0.01);  // default kept
  EXPECT_DOUBLE_EQ(s->gnss.fixed_sigma_m, 0.03);
  EXPECT_FALSE(s->expect.complete);
  EXPECT_DOUBLE_EQ(s->expect.max_safety_stop_s, 12.5);
  EXPECT_EQ(s->expect.min_battery_returns, 2);
  ASSERT_EQ(s->boxes.size(), 2u);
  EXPECT_DOUBLE_EQ(*s->boxes[0].at.route_fraction, 0.4);
  EXPECT_DOUBLE_EQ(s->boxes[0].at.offset.y, 0.5);
  EXPECT_NEAR(s->boxes[0].yaw_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s->boxes[1].at.p->x, 3.0);
  ASSERT_EQ(s->pedestrians.size(), 2u);
  EXPECT_EQ(s->pedestrians[0].path.size(), 2u);
  EXPECT_FALSE(s->pedestrians[1].loop);
  ASSERT_EQ(s->faults.size(), 2u);
  EXPECT_NE(s->active(FaultKind::gnss_outage, 60.0), nullptr);
  EXPECT_EQ(s->active(FaultKind::gnss_outage, 75.0), nullptr);
  EXPECT_EQ(s->active(FaultKind::gnss_outage, 59.9), nullptr);
  EXPECT_DOUBLE_EQ(s->active(FaultKind::can_frame_loss, 105.0)->value, 0.3);
}

TEST(Scenario, ErrorsNameTheKeyAndValue) {
  auto unknown = parse_scenario("[[fault]]\nkind = \"gnss_outgae\"\n", "a.toml");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().find("a.toml"), std::string::npos);
  EXPECT_NE(unknown.error().find("gnss_outgae"), std::string::npos);
  auto typo = parse_scenario("[vehicle]\nslipp = 0.1\n", "b.toml");
  ASSERT_FALSE(typo);
  EXPECT_NE(typo.error().find("slipp"), std::string::npos);
  auto range = parse_scenario("[[fault]]\nkind = \"can_frame_loss\"\nstart_s = 1\nend_s = 2\nvalue = 3\n", "c.toml");
  ASSERT_FALSE(range);
  EXPECT_NE(range.error().find("probability"), std::string::npos);
  auto order = parse_scenario("[[fault]]\nkind = \"lidar_dropout\"\nstart_s = 5\nend_s = 2\n", "d.toml");
  ASSERT_FALSE(order);
  auto nowhere = parse_scenario("[[box]]\nlength_m = 1\n", "e.toml");
  ASSERT_FALSE(nowhere);
  EXPECT_NE(nowhere.error().find("at_route"), std::string::npos);
  auto syntax = parse_scenario("name = \n", "f.toml");
  ASSERT_FALSE(syntax);
  EXPECT_NE(syntax.error().find("f.toml:1"), std::string::npos) << syntax.error();
}

}  // namespace
}  // namespace swath::sim
