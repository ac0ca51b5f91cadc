// What `swath eval` reads from a mission log (MCAP, JSON messages). Topics and fields:
//   /truth/pose      {x, y, yaw, tool}            simulator ground truth (absent on a robot)
//   /sim/estimate    {x, y, yaw, tool}            the executor's on-line estimate
//   /sensors/gnss    {x, y, q, sigma}             master-antenna fix in the route's local frame,
//                                                 GGA quality (4 fixed, 5 float, 1 single), GST sigma
//   /sensors/heading {yaw, sigma}                 dual-antenna yaw (ENU, rad), its sigma (rad)
//   /sensors/odom    {left_m, right_m, tool}      cumulative wheel travel from the encoders at the
//                                                 configured wheel radius; tool output state
// Times are the MCAP log times. Unknown topics are ignored.
#pragma once

#include <filesystem>
#include <vector>

#include "formats/geo/geometry.hpp"

namespace swath::eval {

struct TrajPoint {
  double t_s = 0.0;
  Pose2 pose;
  bool tool_on = false;
};

struct GnssObs {
  double t_s = 0.0;
  Point2 p;
  int quality = 0;
  double sigma_m = 0.0;
};

struct HeadingObs {
  double t_s = 0.0;
  double yaw_rad = 0.0;
  double sigma_rad = 0.0;
};

struct OdomObs {
  double t_s = 0.0;
  double left_m = 0.0;
  double right_m = 0.0;
  bool tool_on = false;
};

struct MissionLog {
  std::vector<TrajPoint> truth;
  std::vector<TrajPoint> estimate;
  std::vector<GnssObs> gnss;
  std::vector<HeadingObs> heading;
  std::vector<OdomObs> odom;
};

// Throws std::runtime_error naming the file, topic and message index on bad content.
MissionLog read_mission_log(const std::filesystem::path& mcap_path);

}  // namespace swath::eval
