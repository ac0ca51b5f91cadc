#include "executor/io/lidar_udp/lidar_udp.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

namespace swath::io {
namespace {

std::vector<exec::LidarPoint> ring(int n) {
  std::vector<exec::LidarPoint> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    pts.push_back({static_cast<float>(5 * std::cos(a)), static_cast<float>(5 * std::sin(a)), 0.1f, i % 3 != 0});
  }
  return pts;
}

// One scan as datagrams of at most `per` points.
std::vector<std::vector<std::uint8_t>> datagrams(std::uint32_t id, const std::vector<exec::LidarPoint>& pts, std::size_t per) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t i = 0; i < pts.size(); i += per) {
    const std::size_t n = std::min(per, pts.size() - i);
    out.emplace_back();
    encode_lidar_datagram(id, 1000 + id, static_cast<std::uint32_t>(i), i + n == pts.size(),
                          std::span(pts).subspan(i, n), out.back());
  }
  return out;
}

TEST(LidarUdp, RoundTripsAndAppliesTheMount) {
  const auto pts = ring(250);
  LidarAssembler a({0.3, 0.1, 0.45, M_PI / 2}, 1000);
  const auto dg = datagrams(7, pts, 100);
  ASSERT_EQ(dg.size(), 3u);
  EXPECT_FALSE(a.feed(dg[0]));
  EXPECT_FALSE(a.feed(dg[1]));
  ASSERT_TRUE(a.feed(dg[2]));
  ASSERT_EQ(a.scan().size(), 250u);
  // Rotated by 90°: sensor x becomes body y.
  EXPECT_NEAR(a.scan()[0].x_m, 0.3, 1e-5);
  EXPECT_NEAR(a.scan()[0].y_m, 0.1 + 5.0, 1e-5);
  EXPECT_NEAR(a.scan()[0].z_m, 0.55, 1e-5);
  EXPECT_FALSE(a.scan()[0].hit);
  EXPECT_TRUE(a.scan()[1].hit);
}

TEST(LidarUdp, ALostDatagramDropsTheScanAndTheNextOneIsWhole) {
  LidarAssembler a({}, 1000);
  const auto first = datagrams(1, ring(250), 100), second = datagrams(2, ring(250), 100);
  a.feed(first[0]);
  a.feed(first[2]);  // the middle one was lost
  EXPECT_EQ(a.stats().scans, 0u);
  for (const auto& d : second) a.feed(d);
  EXPECT_EQ(a.stats().scans, 1u);
  EXPECT_EQ(a.stats().incomplete_scans, 1u);
  EXPECT_EQ(a.scan().size(), 250u);
}

TEST(LidarUdp, MalformedDatagramsAreCountedNotTrusted) {
  LidarAssembler a({}, 10);
  auto good = datagrams(1, ring(5), 5)[0];
  LidarDatagram d;
  EXPECT_STREQ(decode_lidar_datagram(std::span(good).first(10), d), "shorter than the 24-byte header");
  auto bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_STREQ(decode_lidar_datagram(bad_magic, d), "bad magic (expected SWL1)");
  auto bad_len = good;
  bad_len.pop_back();
  EXPECT_STREQ(decode_lidar_datagram(bad_len, d), "length does not match the point count");
  auto nan = good;
  const float q = std::nanf("");
  std::memcpy(nan.data() + kLidarHeaderBytes, &q, 4);
  EXPECT_STREQ(decode_lidar_datagram(nan, d), "a point is not finite");
  EXPECT_FALSE(a.feed(bad_magic));
  EXPECT_EQ(a.stats().malformed, 1u);
  EXPECT_TRUE(a.feed(good));
}

TEST(LidarUdp, MoreThanTheCapacityIsCutNotOverrun) {
  LidarAssembler a({}, 100);
  for (const auto& d : datagrams(3, ring(250), 100)) a.feed(d);
  EXPECT_EQ(a.scan().size(), 100u);
  EXPECT_GE(a.stats().overflow, 1u);
}

TEST(LidarUdp, ReceivesOverARealSocket) {
  auto rx = LidarUdpReceiver::open(0);
  ASSERT_TRUE(rx.ok()) << rx.error();
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(rx->port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  for (const auto& d : datagrams(9, ring(1000), 200)) {
    ASSERT_EQ(::sendto(tx, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(d.size()));
  }
  ::close(tx);
  LidarAssembler a({}, 2000);
  ::usleep(20000);
  EXPECT_TRUE(rx->drain(a));
  EXPECT_EQ(a.scan().size(), 1000u);
  EXPECT_FALSE(rx->drain(a));  // nothing more pending, and it does not block
}

}  // namespace
}  // namespace swath::io
