// Must show (issue 8): docking success (here all 100 of 100 trials, >= 98 % asked) and few retries from the staging pose with up
// to 0.3 m and 15° initial error, the real detector on rendered images.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "sim/camera/docking_trials.hpp"

namespace swath::sim {
namespace {

TEST(DockingTrials, AllOf100DockAndFewNeedARetry) {
  DockingTrialSetup setup;
  int ok = 0, retried = 0;
  double worst_lateral = 0, worst_yaw = 0, total_time = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const auto r = run_docking_trial(setup, seed);
    ok += r.success;
    retried += r.attempts > 1;
    if (std::getenv("SWATH_DOCK_TRIALS_DETAIL") != nullptr) {
      std::printf("seed %3llu attempts %d aborted %d  truth y %+.4f yaw %+.4f  est y %+.4f yaw %+.4f  x %.3f\n",
                  static_cast<unsigned long long>(seed), r.attempts, r.first_approach_aborted,
                  r.first_end_truth.y_m, r.first_end_truth.yaw_rad, r.first_end_estimate.y_m,
                  r.first_end_estimate.yaw_rad, r.first_end_truth.x_m);
    }
    if (r.success) {
      worst_lateral = std::max(worst_lateral, std::abs(r.final_lateral_m));
      worst_yaw = std::max(worst_yaw, std::abs(r.final_yaw_rad));
      total_time += r.duration_s;
    } else {
      std::printf("trial %llu failed after %d attempts\n", static_cast<unsigned long long>(seed), r.attempts);
    }
  }
  std::printf("docking: %d/100 succeeded, %d needed a retry, worst lateral %.3f m, worst yaw %.3f rad, mean time %.1f s\n",
              ok, retried, worst_lateral, worst_yaw, ok ? total_time / ok : 0.0);
  RecordProperty("docking_success_of_100", ok);
  RecordProperty("docking_retries_of_100", retried);
  EXPECT_EQ(ok, 100);
  // Most approaches must dock first time: a retry costs ~17 s in a mission. The prior-led IPPE
  // choice and the proportional look-ahead needed 22 retries here; the fixed controller 3.
  EXPECT_LE(retried, 8);
}

}  // namespace
}  // namespace swath::sim
