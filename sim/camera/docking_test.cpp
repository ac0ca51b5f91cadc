// Docking controller behaviour, closed loop on rendered images (fast cases).
#include <gtest/gtest.h>

#include "sim/camera/docking_trials.hpp"

namespace swath::sim {
namespace {

TEST(Docking, DocksFromTheStagingPoseItself) {
  DockingTrialSetup s;
  s.max_start_offset_m = 0.0;
  s.max_start_yaw_rad = 0.0;
  const auto r = run_docking_trial(s, 3);
  EXPECT_TRUE(r.success);
  // The prior's heading error (2° sigma) may cost one retry: far off, PnP barely corrects it.
  EXPECT_LE(r.attempts, 2);
  EXPECT_LT(std::abs(r.final_lateral_m), 0.03);
}

TEST(Docking, DocksFromTheWorstCornerOfTheStartRegion) {
  DockingTrialSetup s;
  for (std::uint64_t seed : {11, 12}) {
    const auto r = run_docking_trial(s, seed);
    EXPECT_TRUE(r.success) << seed;
  }
}

TEST(Docking, AbortsAnApproachThatAMisalignedRobotCannotFinish) {
  DockingTrialSetup s;
  s.bump_at_remaining_m = 0.10;  // inside the final zone: no room left to turn back onto the axis
  s.bump_yaw_rad = 0.15;         // 8.6°, beyond the contacts' 5°
  const auto r = run_docking_trial(s, 3);
  EXPECT_TRUE(r.first_approach_aborted);
  EXPECT_GT(std::abs(r.first_end_truth.yaw_rad), s.contact_yaw_rad);
  EXPECT_GE(r.attempts, 2);
  EXPECT_TRUE(r.success);  // the retry docks
}

TEST(Docking, WithoutTheMarkerItGivesUpAfterThreeRetries) {
  DockingTrialSetup s;
  s.params.geometry.marker_height_m = 5.0;  // far above the camera's view: never detected
  s.timeout_s = 200;
  const auto r = run_docking_trial(s, 5);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.attempts, 4);  // the first attempt and 3 retries
}

}  // namespace
}  // namespace swath::sim
