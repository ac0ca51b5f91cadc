// LiDAR input types shared by the costmap (which consumes them) and the executor facade
// (executor/app/executor.hpp, which receives them from the simulator or the LiDAR adapter).
#pragma once

#include <span>

namespace swath::exec {

// One LiDAR return in the body frame of the reference point (x forward, y left, z up), metres.
// A beam without a return is given at the sensor's maximum range with hit = false, so the
// costmap can clear along it.
struct LidarPoint {
  float x_m = 0.f;
  float y_m = 0.f;
  float z_m = 0.f;
  bool hit = true;
};

struct LidarScan {
  double t_s = 0.0;
  std::span<const LidarPoint> points;
};

}  // namespace swath::exec
