// Footprint of `swath-exec run` during a simulated mission: the real binary as its own process
// on a SEQPACKET base link (the firmware emulator and a simple vehicle here), GNSS bytes on a
// pty and LiDAR datagrams over UDP, in real time. Reports peak resident memory (VmHWM) and the
// stripped binary size. Goal (issue 8): RSS <= 30 MB, binary <= 5 MB. Reported, not asserted.
#include <benchmark/benchmark.h>
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pty.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>

#include "executor/app/executor_test_rig.hpp"
#include "executor/io/lidar_udp/lidar_udp.hpp"
#include "executor/io/route_store/route_store.hpp"
#include "formats/route/route_codec.hpp"

namespace {

std::string exe_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::string p(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  return p.substr(0, p.rfind('/'));
}

double status_kb(pid_t pid, const char* key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::atof(line.c_str() + std::strlen(key));
  }
  return 0.0;
}

void ExecFootprint(benchmark::State& state) {
  using namespace swath;
  const double seconds = std::getenv("SWATH_FOOTPRINT_SECONDS") ? std::atof(std::getenv("SWATH_FOOTPRINT_SECONDS")) : 40.0;
  const std::string bin = exe_dir() + "/swath-exec";
  char tmpl[] = "/tmp/swath-footprint-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  const Route route = exec::testing::small_route();
  auto bytes = encode_route(route);
  if (!bytes) {
    state.SkipWithError(("encode_route: " + bytes.error()).c_str());
    return;
  }
  exec::RouteStore store(dir + "/store");
  if (auto r = store.install(*bytes); !r) {
    state.SkipWithError(("install: " + r.error()).c_str());
    return;
  }
  std::ofstream(dir + "/robot.toml") << "[battery]\nlow_soc = 0.25\n";

  for (auto _ : state) {
    int fds[2];
    fw::SeqpacketTransport::make_fd_pair(fds);
    int master = -1, slave = -1;
    char pty_name[256];
    ::openpty(&master, &slave, pty_name, nullptr, nullptr);
    const int port = 40000 + ::getpid() % 20000;
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      ::fcntl(fds[1], F_SETFD, 0);
      const std::string fd = std::to_string(fds[1]), dur = std::to_string(seconds), p = std::to_string(port);
      ::execl(bin.c_str(), bin.c_str(), "run", "--store", (dir + "/store").c_str(), "--config",
              (dir + "/robot.toml").c_str(), "--can-seqpacket-fd", fd.c_str(), "--gnss", pty_name,
              "--lidar-port", p.c_str(), "--duration", dur.c_str(), "--quiet", static_cast<char*>(nullptr));
      std::perror("exec swath-exec");
      std::_Exit(127);
    }
    ::close(fds[1]);
    ::close(slave);
    fw::SeqpacketTransport link(fds[0]);
    fw::BaseEmulator base(link, {});
    sim::Scenario sc;
    exec::RobotConfig cfg;
    sim::DiffDrive vehicle(exec::docked_pose(route.dock, cfg.docking.geometry), cfg.localization.track_width_m, sc.vehicle, 3);
    sim::GnssEmitter gnss(LocalFrame(route.origin), sc.gnss, sim::Antennas{}, 5);
    const int udp = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    std::vector<exec::LidarPoint> beams(360);
    for (std::size_t i = 0; i < beams.size(); ++i) {
      const double a = 2 * M_PI * static_cast<double>(i) / 360.0;
      beams[i] = {static_cast<float>(10 * std::cos(a)), static_cast<float>(10 * std::sin(a)), 0.0f, false};
    }
    std::string nmea;
    std::vector<std::uint8_t> dgram;
    double peak_rss_kb = 0;
    const auto start = std::chrono::steady_clock::now();
    std::uint32_t scan_id = 0;
    for (long k = 0;; ++k) {
      const double t = 0.01 * static_cast<double>(k);
      std::this_thread::sleep_until(start + std::chrono::microseconds(10000 * k));
      base.step(t);
      vehicle.step(0.01, base.left_speed_mps(), base.right_speed_mps());
      const Pose2 rel = exec::pose_relative(exec::docked_pose(route.dock, cfg.docking.geometry), vehicle.pose());
      base.set_charger_contact(std::abs(rel.x_m) < 0.03 && std::abs(rel.y_m) < 0.03 && std::abs(rel.yaw_rad) < 0.087);
      if (k % 10 == 0) {
        nmea.clear();
        gnss.emit(t, vehicle.pose(), vehicle.speed_mps(), sc, nmea);
        if (::write(master, nmea.data(), nmea.size()) < 0) break;
        dgram.clear();
        io::encode_lidar_datagram(++scan_id, static_cast<std::uint64_t>(t * 1e6), 0, true, beams, dgram);
        ::sendto(udp, dgram.data(), dgram.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
      }
      if (k % 100 == 0) {
        peak_rss_kb = std::max(peak_rss_kb, status_kb(pid, "VmHWM:"));
        int st = 0;
        if (::waitpid(pid, &st, WNOHANG) == pid) break;
      }
    }
    ::close(udp);
    ::close(master);
    int st = 0;
    ::waitpid(pid, &st, 0);
    state.counters["peak_rss_MB"] = peak_rss_kb / 1024.0;
    state.counters["distance_m"] = vehicle.distance_m();
    state.counters["exit_code"] = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  struct stat sb{};
  ::stat(bin.c_str(), &sb);
  state.counters["binary_MB"] = static_cast<double>(sb.st_size) / 1e6;
  const std::string stripped = dir + "/swath-exec.stripped";
  if (std::system(("strip -o " + stripped + " " + bin).c_str()) == 0 && ::stat(stripped.c_str(), &sb) == 0) {
    state.counters["stripped_binary_MB"] = static_cast<double>(sb.st_size) / 1e6;
  }
  std::system(("rm -rf " + dir).c_str());
}

BENCHMARK(ExecFootprint)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
