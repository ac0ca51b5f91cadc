// Power-cut test: the real `swath-exec install` is SIGKILLed at random points, 240 times in a
// row on one store; after every kill the active route must decode and be exactly the old or
// the new route. Half the trials stop the installer at a random numbered step (so every step
// is hit), half kill it after a random delay while it runs with small per-step sleeps.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "executor/io/route_store/route_store.hpp"
#include "formats/route/route_test_util.hpp"

namespace swath::exec {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

struct Child {
  pid_t pid = -1;
  int stderr_fd = -1;
};

Child spawn_install(const fs::path& route, const fs::path& store, const std::string& env) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], STDERR_FILENO);
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    const std::string exe = std::string(SWATH_BIN_DIR) + "/swath-exec";
    putenv(const_cast<char*>(env.c_str()));
    execl(exe.c_str(), exe.c_str(), "install", route.c_str(), "--store", store.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  return {pid, fds[0]};
}

// Reads the child's stderr until it says it paused (true) or closes it (false).
bool wait_for_pause(int fd) {
  std::string text;
  char buf[256];
  for (;;) {
    const ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return false;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.find("paused at step") != std::string::npos) return true;
  }
}

TEST(RouteStorePowerCut, KilledInstallLeavesOldOrNewRoute) {
  const fs::path dir = fs::temp_directory_path() / ("powercut_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path store_dir = dir / "store";
  // Two routes of different sizes, large enough that writing them takes several syscalls.
  Route ra = swath::testing::boustrophedon_route(3000.0, 0.5, 40.0, 0.9);
  Route rb = swath::testing::sample_route();
  const Bytes a = encode_route(ra).value();
  const Bytes b = encode_route(rb).value();
  ASSERT_FALSE(write_route_file(dir / "a.swr", a));
  ASSERT_FALSE(write_route_file(dir / "b.swr", b));
  ASSERT_TRUE(RouteStore(store_dir).install(a).ok());

  // Calibrate the random kills: how long one uninterrupted install of each route takes here.
  const std::string delay_env = "SWATH_INSTALL_STEP_DELAY_US=300";
  const auto full_install_us = [&](const fs::path& route) {
    const auto t0 = std::chrono::steady_clock::now();
    Child c = spawn_install(route, dir / "calibration", delay_env);
    int status = 0;
    waitpid(c.pid, &status, 0);
    close(c.stderr_fd);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::steady_clock::now() - t0).count();
  };
  full_install_us(dir / "a.swr");  // warm-up: the first install also creates the store
  const long long full_us_a = full_install_us(dir / "a.swr");
  const long long full_us_b = full_install_us(dir / "b.swr");

  std::mt19937 rng(20261212);
  int ended_old = 0, ended_new = 0, paused = 0, random_old = 0, random_new = 0;
  constexpr int kTrials = 240;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Bytes before = RouteStore(store_dir).load_active().value();
    const bool next_is_b = before == a;
    const Bytes& next = next_is_b ? b : a;
    const fs::path next_file = dir / (next_is_b ? "b.swr" : "a.swr");

    const bool pause_mode = trial % 2 == 0;
    const int step = 1 + static_cast<int>(rng() % 12);
    const std::string env = pause_mode
                                ? "SWATH_INSTALL_PAUSE_AT=" + std::to_string(step)
                                : delay_env;
    Child c = spawn_install(next_file, store_dir, env);
    ASSERT_GT(c.pid, 0);
    if (pause_mode) {
      ASSERT_TRUE(wait_for_pause(c.stderr_fd)) << "installer never reached step " << step;
      ++paused;
    } else {
      const long long full_us = next_is_b ? full_us_b : full_us_a;
      std::this_thread::sleep_for(std::chrono::microseconds(rng() % (full_us * 5 / 4 + 1)));
    }
    kill(c.pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(c.pid, &status, 0), c.pid);
    close(c.stderr_fd);
    if (WIFEXITED(status)) {
      ASSERT_EQ(WEXITSTATUS(status), 0) << "install failed on its own in trial " << trial;
    }

    auto active = RouteStore(store_dir).load_active();
    ASSERT_TRUE(active.ok()) << "trial " << trial << ": " << active.error();
    ASSERT_TRUE(*active == before || *active == next) << "trial " << trial << ": a mix";
    if (pause_mode) {
      // The pointer's rename (step 11) is the one moment the active route changes.
      EXPECT_EQ(*active == next, step >= 11) << "trial " << trial << " step " << step;
    }
    (*active == next ? ended_new : ended_old) += 1;
    if (!pause_mode) (*active == next ? random_new : random_old) += 1;
  }
  EXPECT_EQ(paused, kTrials / 2);
  EXPECT_GT(ended_old, 0);
  EXPECT_GT(ended_new, 0);
  // The random kills must land both before and after the switch, or they test nothing.
  EXPECT_GT(random_old, 0);
  EXPECT_GT(random_new, 0);
  std::printf("power-cut trials: %d, ended with the old route %d, with the new route %d "
              "(random-delay kills: %d old, %d new)\n",
              kTrials, ended_old, ended_new, random_old, random_new);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace swath::exec
