// Every failsafe in its enabled and disabled state (ArduPilot's habit, FACTS.md).
#include "executor/mission/safety/safety_monitor.hpp"

#include <gtest/gtest.h>

#include <string>

namespace swath::exec {
namespace {

const Ring kField{{0, 0}, {20, 0}, {20, 10}, {0, 10}};

// Healthy inputs at time t, well inside the field.
SafetyInputs healthy(double t) {
  SafetyInputs in;
  in.t_s = t;
  in.pose = {5, 5, 0};
  in.pose_sigma_m = 0.03;
  in.yaw_sigma_rad = 0.01;
  in.last_gnss_s = in.last_lidar_s = in.last_base_s = t;
  in.nearest_obstacle_m = 5.0;
  return in;
}

std::string names(std::uint16_t f) {
  char buf[160];
  return describe_faults(f, buf, sizeof buf);
}

struct Case {
  const char* name;
  SafetyFault fault;
  void (*disable)(SafetyParams&);
  void (*break_it)(SafetyInputs&);
};

const Case kCases[] = {
    {"geofence", kFaultGeofence, [](SafetyParams& p) { p.geofence_enabled = false; },
     [](SafetyInputs& in) { in.pose = {20.5, 5, 0}; }},
    {"gnss_stale", kFaultGnssStale, [](SafetyParams& p) { p.stale_sensors_enabled = false; },
     [](SafetyInputs& in) { in.last_gnss_s = in.t_s - 1.5; }},
    {"lidar_stale", kFaultLidarStale, [](SafetyParams& p) { p.stale_sensors_enabled = false; },
     [](SafetyInputs& in) { in.last_lidar_s = in.t_s - 0.8; }},
    {"base_stale", kFaultBaseStale, [](SafetyParams& p) { p.stale_sensors_enabled = false; },
     [](SafetyInputs& in) { in.last_base_s = in.t_s - 0.5; }},
    {"localization", kFaultLocalization, [](SafetyParams& p) { p.localization_enabled = false; },
     [](SafetyInputs& in) { in.pose_sigma_m = 0.8; }},
    {"stop_zone", kFaultStopZone, [](SafetyParams& p) { p.stop_zone_enabled = false; },
     [](SafetyInputs& in) { in.nearest_obstacle_m = 0.5; }},
    {"estop", kFaultEstop, [](SafetyParams& p) { p.estop_enabled = false; },
     [](SafetyInputs& in) { in.estop = true; }},
};

TEST(Safety, HealthyInputsRaiseNothing) {
  SafetyMonitor m({}, kField);
  for (double t = 0; t < 5; t += 0.05) EXPECT_EQ(m.update(healthy(t)), kFaultNone);
  EXPECT_FALSE(m.stop());
}

TEST(Safety, EachFailsafeStopsWhenEnabled) {
  for (const Case& c : kCases) {
    SafetyMonitor m({}, kField);
    m.update(healthy(0));
    SafetyInputs bad = healthy(1);
    c.break_it(bad);
    EXPECT_EQ(m.update(bad), c.fault) << c.name;
    EXPECT_TRUE(m.stop()) << c.name;
    EXPECT_EQ(names(m.faults()), c.name);
  }
}

TEST(Safety, EachFailsafeIsSilentWhenDisabled) {
  for (const Case& c : kCases) {
    SafetyParams p;
    c.disable(p);
    SafetyMonitor m(p, kField);
    SafetyInputs bad = healthy(1);
    c.break_it(bad);
    EXPECT_EQ(m.update(bad) & c.fault, 0) << c.name;
  }
}

TEST(Safety, GeofenceUsesTheMarginAndLatches) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.pose = {20.2, 5, 0};  // outside, but within the 0.3 m margin
  EXPECT_EQ(m.update(in), kFaultNone);
  EXPECT_NEAR(m.outside_distance_m({20.2, 5}), 0.2, 1e-9);
  EXPECT_NEAR(m.outside_distance_m({5, 5}), -5.0, 1e-9);
  in.pose = {20.4, 5, 0};
  EXPECT_EQ(m.update(in), kFaultGeofence);
  in = healthy(10);  // back inside: still stopped until an operator resets it
  EXPECT_EQ(m.update(in), kFaultGeofence);
  EXPECT_EQ(m.geofence_breaches(), 1u);
  m.reset_geofence();
  EXPECT_EQ(m.update(healthy(11)), kFaultNone);
}

TEST(Safety, TransientFaultsClearAfterTheHoldTime) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.nearest_obstacle_m = 0.4;
  EXPECT_EQ(m.update(in), kFaultStopZone);
  EXPECT_EQ(m.update(healthy(0.5)), kFaultStopZone);  // held
  EXPECT_EQ(m.update(healthy(1.05)), kFaultNone);
}

TEST(Safety, SensorsNeverSeenAreStale) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.last_gnss_s = in.last_lidar_s = in.last_base_s = -1e300;
  EXPECT_EQ(m.update(in), kFaultGnssStale | kFaultLidarStale | kFaultBaseStale);
}

TEST(Safety, NaNSigmaIsDegraded) {
  SafetyMonitor m({}, kField);
  SafetyInputs in = healthy(0);
  in.pose_sigma_m = std::nan("");
  EXPECT_EQ(m.update(in), kFaultLocalization);
}

}  // namespace
}  // namespace swath::exec
