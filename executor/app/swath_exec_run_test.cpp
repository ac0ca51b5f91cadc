// `swath-exec run` as a real process on a simulated robot: it drives, and on SIGTERM it stops
// the wheels itself (explicit zero commands) before the base's watchdog would.
#include <gtest/gtest.h>

#include "executor/app/exec_process_rig.hpp"

namespace swath::exec {
namespace {

TEST(SwathExecRun, DrivesAndStopsTheWheelsFirstOnSigterm) {
  testing::ExecProcess p(SWATH_BIN_DIR "/swath-exec", 60.0);
  ASSERT_TRUE(p.error.empty()) << p.error;
  // Undocking starts once GNSS, LiDAR and base feedback are all flowing.
  p.run(30.0, [&] { return std::abs(p.base->left_speed_mps() + p.base->right_speed_mps()) > 0.1; });
  ASSERT_FALSE(p.exited) << "swath-exec exited early, status " << p.exit_status;
  ASSERT_GT(std::abs(p.base->left_speed_mps() + p.base->right_speed_mps()), 0.1) << "the robot never moved";
  ::kill(p.pid, SIGTERM);
  const double t_signal = p.t;
  p.run(1.0, [&] { return std::abs(p.base->left_speed_mps()) + std::abs(p.base->right_speed_mps()) < 1e-3; });
  const double t_stopped = p.t;
  EXPECT_EQ(p.base->stats().watchdog_trips, 0u) << "stopped by the watchdog, not by swath-exec";
  EXPECT_LT(t_stopped - t_signal, 0.5);
  p.run(2.0);
  p.wait();
  ASSERT_TRUE(WIFEXITED(p.exit_status));
  EXPECT_EQ(WEXITSTATUS(p.exit_status), 0);
  EXPECT_GT(p.peak_rss_kb, 0.0);
}

}  // namespace
}  // namespace swath::exec
