// `swath-exec run` as a real process on a simulated robot: it drives, and on SIGTERM it stops
// the wheels itself (explicit zero commands) before the base's watchdog would; `swath-exec
// reset` reaches it over its control socket.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "executor/app/exec_process_rig.hpp"
#include "formats/mcap/mcap.hpp"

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

// `--log FILE.mcap`: the mission log a real run writes is a valid MCAP (our reader checks every
// CRC and the summary) with the executor's topics, and the messages describe this run.
TEST(SwathExecRun, LogsTheMissionAsMcap) {
  testing::ExecProcess p(SWATH_BIN_DIR "/swath-exec", 60.0, "mission.mcap");
  ASSERT_TRUE(p.error.empty()) << p.error;
  p.run(30.0, [&] { return std::abs(p.base->left_speed_mps() + p.base->right_speed_mps()) > 0.1; });
  ASSERT_FALSE(p.exited) << "swath-exec exited early, status " << p.exit_status;
  p.run(3.0);  // undock for a while so the log holds motion
  const Pose2 truth = p.vehicle->pose();
  ::kill(p.pid, SIGTERM);
  p.run(2.0);
  p.wait();
  ASSERT_TRUE(WIFEXITED(p.exit_status));
  ASSERT_EQ(WEXITSTATUS(p.exit_status), 0);

  auto file = mcap::read_file(p.log_path);
  ASSERT_TRUE(file.ok()) << file.error();
  EXPECT_TRUE(file->has_summary) << "the log was not closed on SIGTERM";
  EXPECT_EQ(file->library, "swath-exec");
  std::map<std::string, std::vector<nlohmann::json>> by_topic;
  std::map<std::string, double> last_t;
  for (const mcap::Message& m : file->messages) {
    const auto j = nlohmann::json::parse(m.data, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << m.topic << ": not JSON: " << m.data;
    EXPECT_GE(m.t_s(), last_t[m.topic]) << m.topic << " goes back in time";
    last_t[m.topic] = m.t_s();
    by_topic[m.topic].push_back(j);
  }
  for (const char* topic : {"/estimate/pose", "/cmd_vel", "/mission/state", "/goals", "/mission/checkpoint"}) {
    EXPECT_TRUE(by_topic.contains(topic)) << "no " << topic;
  }

  // The pose at 10 Hz over the run, ending where the simulated robot really is.
  const auto& poses = by_topic["/estimate/pose"];
  ASSERT_FALSE(poses.empty());
  EXPECT_GT(poses.size(), 20u);
  const auto& last = poses.back();
  EXPECT_LT(std::hypot(last["x"].get<double>() - truth.x_m, last["y"].get<double>() - truth.y_m), 0.5)
      << last.dump() << " vs true (" << truth.x_m << ", " << truth.y_m << ")";
  EXPECT_FALSE(last["degraded"].get<bool>());

  // The robot drove off the plate (the wheels the test saw turning), so the logged commands did.
  double max_speed = 0.0;
  for (const auto& c : by_topic["/cmd_vel"]) max_speed = std::max(max_speed, std::abs(c["v"].get<double>()));
  EXPECT_GT(max_speed, 0.05);

  std::set<std::string> states;
  for (const auto& s : by_topic["/mission/state"]) states.insert(s["state"].get<std::string>());
  EXPECT_TRUE(states.contains("undocking")) << by_topic["/mission/state"].size() << " state messages";
  EXPECT_FALSE(states.contains("failed"));

  ASSERT_FALSE(by_topic["/goals"].empty());
  EXPECT_EQ(by_topic["/goals"].front()["total"].get<std::size_t>(), p.route.waypoints.size());
  ASSERT_EQ(by_topic["/mission/checkpoint"].size(), 1u);
  EXPECT_NE(by_topic["/mission/checkpoint"][0]["note"].get<std::string>().find("no checkpoint"), std::string::npos);
}

// `swath-exec reset` as its own process, while the simulated robot keeps running; returns the
// exit code and what it printed (stdout and stderr).
std::pair<int, std::string> exec_reset(testing::ExecProcess& p, const std::string& socket) {
  const std::string out = p.dir + "/reset.out";
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::freopen(out.c_str(), "w", stdout);
    ::dup2(::fileno(stdout), 2);
    const std::string bin = SWATH_BIN_DIR "/swath-exec";
    ::execl(bin.c_str(), bin.c_str(), "reset", "--socket", socket.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  int status = 0;
  bool done = false;
  p.run(10.0, [&] { return done = ::waitpid(pid, &status, WNOHANG) == pid; });
  if (!done) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return {done && WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

bool wheels_turning(const testing::ExecProcess& p) {
  return std::abs(p.base->left_speed_mps()) + std::abs(p.base->right_speed_mps()) > 0.02;
}

// The operator's reset reaches a running executor over its control socket: refused while the
// e-stop is pressed, and after the release the robot stays still until the reset, then drives.
TEST(SwathExecRun, ResetReachesTheRunningExecutorAndOnlyItRestartsAfterAnEstop) {
  testing::ExecProcess p(SWATH_BIN_DIR "/swath-exec", 120.0);
  ASSERT_TRUE(p.error.empty()) << p.error;
  const auto [rc_nobody, nobody] = exec_reset(p, p.dir + "/nobody.sock");
  EXPECT_NE(rc_nobody, 0) << nobody;
  EXPECT_NE(nobody.find("no executor answers"), std::string::npos) << nobody;
  EXPECT_NE(nobody.find("check that"), std::string::npos) << nobody;

  p.run(30.0, [&] { return wheels_turning(p); });
  ASSERT_FALSE(p.exited) << "swath-exec exited early, status " << p.exit_status;
  ASSERT_TRUE(wheels_turning(p)) << "the robot never moved";
  p.base->set_estop(true);
  p.run(2.0);
  const auto [rc_pressed, pressed] = exec_reset(p, p.socket_path);
  EXPECT_NE(rc_pressed, 0) << pressed;
  EXPECT_NE(pressed.find("e-stop is still pressed"), std::string::npos) << pressed;

  p.base->set_estop(false);
  bool moved = false;
  p.run(5.0, [&] { return moved = wheels_turning(p); });
  EXPECT_FALSE(moved) << "the robot drove after the release without a reset";
  const auto [rc_reset, reset] = exec_reset(p, p.socket_path);
  EXPECT_EQ(rc_reset, 0) << reset;
  EXPECT_EQ(reset.rfind("reset: cleared estop", 0), 0u) << reset;
  EXPECT_NE(reset.find("base re-arm sent"), std::string::npos) << reset;
  p.run(15.0, [&] { return wheels_turning(p); });
  EXPECT_TRUE(wheels_turning(p)) << "no motion after the operator's reset";
  ::kill(p.pid, SIGTERM);
  p.run(2.0);
  p.wait();
}

}  // namespace
}  // namespace swath::exec
