// EKF predict + update time per 20 Hz cycle (goal: <= 10 us) and GNSS parser throughput on
// a real survey log. Reported, never asserted.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "executor/localization/ekf.hpp"
#include "executor/localization/localizer.hpp"
#include "formats/gnss/gnss_parser.hpp"

namespace {

using namespace swath;

loc::Ekf running_filter() {
  loc::Ekf ekf;
  loc::StateVec x = loc::StateVec::Zero();
  x[loc::kVx] = 0.4;
  x[loc::kWz] = 0.05;
  ekf.set_state(x, loc::StateCov::Identity() * 0.01);
  return ekf;
}

void BM_EkfPredict(benchmark::State& state) {
  loc::Ekf ekf = running_filter();
  for (auto _ : state) {
    ekf.predict(0.05);
    benchmark::DoNotOptimize(ekf.state().data());
  }
}
BENCHMARK(BM_EkfPredict);

// One 20 Hz cycle at its worst: predict, odometry twist, GNSS position and dual-antenna yaw.
void BM_EkfPredictAndAllUpdates(benchmark::State& state) {
  loc::Ekf ekf = running_filter();
  const Eigen::Matrix2d r_odom = Eigen::Matrix2d::Identity() * 1e-4;
  const Eigen::Matrix2d r_pos = Eigen::Matrix2d::Identity() * 2.25e-4;
  const Eigen::Vector2d lever(-0.3, 0.0);
  double t = 0;
  for (auto _ : state) {
    t += 0.05;
    ekf.predict(0.05);
    ekf.update_twist(0.4, 0.05, r_odom, 10.0);
    const double yaw = ekf.state()[loc::kYaw];
    ekf.update_position(Eigen::Vector2d(ekf.state()[loc::kX] + 0.001 - 0.3 * std::cos(yaw),
                                        ekf.state()[loc::kY] - 0.3 * std::sin(yaw)),
                        r_pos, lever, 5.0);
    ekf.update_yaw(yaw + 0.001, 1e-5, 5.0);
    benchmark::DoNotOptimize(ekf.state().data());
  }
}
BENCHMARK(BM_EkfPredictAndAllUpdates);

void BM_EkfUpdatePosition(benchmark::State& state) {
  loc::Ekf ekf = running_filter();
  const Eigen::Matrix2d r = Eigen::Matrix2d::Identity() * 2.25e-4;
  for (auto _ : state) {
    ekf.update_position(Eigen::Vector2d(ekf.state()[loc::kX] - 0.3, ekf.state()[loc::kY]), r,
                        Eigen::Vector2d(-0.3, 0.0), 5.0);
    benchmark::DoNotOptimize(ekf.state().data());
  }
}
BENCHMARK(BM_EkfUpdatePosition);

std::string read_log(const char* site) {
  std::ifstream in(std::string(SWATH_SOURCE_DIR_BENCH) + "/sites/" + site + "/perimeter.nmea",
                   std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct NullSink : gnss::GnssSink {
  std::size_t n = 0;
  void on_gga(const gnss::Gga&) override { ++n; }
  void on_rmc(const gnss::Rmc&) override { ++n; }
  void on_gst(const gnss::Gst&) override { ++n; }
  void on_uniheading(const gnss::UniHeading&) override { ++n; }
};

void BM_GnssParserThroughput(benchmark::State& state) {
  const std::string log = read_log("seq04");
  const std::span<const std::uint8_t> bytes(reinterpret_cast<const std::uint8_t*>(log.data()),
                                            log.size());
  std::size_t sentences = 0;
  for (auto _ : state) {
    gnss::GnssParser parser;
    NullSink sink;
    parser.feed(bytes, sink);
    sentences += sink.n;
    benchmark::DoNotOptimize(sink.n);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * log.size()));
  state.counters["sentences/s"] =
      benchmark::Counter(static_cast<double>(sentences), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GnssParserThroughput)->Unit(benchmark::kMillisecond);

// The front end's 20 Hz cycle as the executor drives it: ticks every cycle, and every other
// cycle one GGA (10 Hz), a #UNIHEADINGA every fourth (5 Hz), parsed from bytes.
void BM_LocalizerCycle(benchmark::State& state) {
  const GeoPoint origin{45.478, 9.234, 167.5};
  const LocalFrame frame(origin);
  loc::Localizer localizer(loc::LocalizerConfig{}, frame);
  const std::string gga =
      "$GNGGA,100000.00,4528.68000000,N,00914.04000000,E,4,28,0.6,119.999,M,47.500,M,1.0,"
      "0001*";
  const std::string body = gga.substr(1, gga.size() - 2);
  char cs[8];
  std::snprintf(cs, sizeof cs, "%02X\r\n", gnss::nmea_checksum(body));
  const std::string gga_line = gga + cs;
  const std::string uni =
      "#UNIHEADINGA,79,GPS,FINE,2242,167498200,0,0,18,22;SOL_COMPUTED,L1_INT,0.6000,90.0000,"
      "0.0000,0.0000,0.1700,0.3400,\"999\",49,37,37,0,3,00,1,51";
  char cs2[16];
  std::snprintf(cs2, sizeof cs2, "*%08x\r\n",
                gnss::unicore_crc32(std::string_view(uni).substr(1)));
  const std::string uni_line = uni + cs2;
  auto as_bytes = [](const std::string& s) {
    return std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()),
                                         s.size());
  };
  double t = 0;
  std::int64_t ticks = 0;
  long cycle = 0;
  for (auto _ : state) {
    t += 0.05;
    ticks += 32;
    localizer.on_wheel_ticks(t, ticks, ticks);
    if (cycle % 2 == 0) localizer.on_gnss_bytes(t, as_bytes(gga_line));
    if (cycle % 4 == 0) localizer.on_gnss_bytes(t, as_bytes(uni_line));
    ++cycle;
    benchmark::DoNotOptimize(localizer.pose());
  }
}
BENCHMARK(BM_LocalizerCycle);

}  // namespace
