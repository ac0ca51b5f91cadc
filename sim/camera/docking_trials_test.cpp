// Must show (issue 8): docking success >= 98 % over 100 trials from the staging pose with up
// to 0.3 m and 15° initial error, the real detector on rendered images.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "sim/camera/docking_trials.hpp"

namespace swath::sim {
namespace {

TEST(DockingTrials, AtLeast98PercentOf100) {
  DockingTrialSetup setup;
  int ok = 0, retried = 0;
  double worst_lateral = 0, total_time = 0;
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
      total_time += r.duration_s;
    } else {
      std::printf("trial %llu failed after %d attempts\n", static_cast<unsigned long long>(seed), r.attempts);
    }
  }
  std::printf("docking: %d/100 succeeded, %d needed a retry, worst lateral %.3f m, mean time %.1f s\n",
              ok, retried, worst_lateral, ok ? total_time / ok : 0.0);
  RecordProperty("docking_success_of_100", ok);
  EXPECT_GE(ok, 98);
}

}  // namespace
}  // namespace swath::sim
