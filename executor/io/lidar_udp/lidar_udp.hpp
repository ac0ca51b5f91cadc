// LiDAR points over UDP (format in README.md): a decoder for one datagram, an assembler that
// turns a scan's datagrams into body-frame points, and a non-blocking UDP receiver. Decoding
// is bounds-checked and returns an error, whatever the bytes; nothing allocates after
// construction.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "executor/costmap/lidar.hpp"
#include "formats/geo/result.hpp"

namespace swath::io {

inline constexpr std::size_t kLidarHeaderBytes = 24;
inline constexpr std::size_t kLidarPointBytes = 13;
inline constexpr std::uint16_t kLidarLastDatagram = 1;

struct LidarDatagram {
  std::uint32_t scan_id = 0;
  std::uint64_t stamp_us = 0;
  std::uint16_t flags = 0;
  std::uint32_t first_index = 0;
  std::span<const std::uint8_t> points;  // count * 13 bytes, decoded by point()
  std::size_t count() const { return points.size() / kLidarPointBytes; }
  exec::LidarPoint point(std::size_t i) const;  // sensor frame
};

// An empty string on success, else what is wrong.
const char* decode_lidar_datagram(std::span<const std::uint8_t> bytes, LidarDatagram& out);
// For senders (the simulator, tests): appends one datagram to `out`.
void encode_lidar_datagram(std::uint32_t scan_id, std::uint64_t stamp_us, std::uint32_t first_index,
                           bool last, std::span<const exec::LidarPoint> points,
                           std::vector<std::uint8_t>& out);

struct LidarMountPose {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0, yaw_rad = 0.0;
};

struct LidarAssemblerStats {
  std::uint64_t datagrams = 0, malformed = 0, scans = 0, incomplete_scans = 0, overflow = 0;
};

class LidarAssembler {
 public:
  LidarAssembler(const LidarMountPose& mount, std::size_t max_points);
  // True when `bytes` completed a scan: scan() then holds it in the body frame.
  bool feed(std::span<const std::uint8_t> bytes);
  std::span<const exec::LidarPoint> scan() const { return {done_.data(), done_n_}; }
  const LidarAssemblerStats& stats() const { return stats_; }

 private:
  LidarMountPose mount_;
  double c_, s_;
  std::vector<exec::LidarPoint> building_, done_;
  std::size_t building_n_ = 0, done_n_ = 0;
  bool have_scan_ = false;
  std::uint32_t scan_id_ = 0;
  std::uint32_t expected_index_ = 0;  // first index the next datagram must carry
  LidarAssemblerStats stats_;
};

class LidarUdpReceiver {
 public:
  // Binds 0.0.0.0:port (port 0: any free one, see port()). Errors name the call.
  static Result<LidarUdpReceiver> open(std::uint16_t port);
  LidarUdpReceiver(LidarUdpReceiver&& o) noexcept;
  LidarUdpReceiver& operator=(LidarUdpReceiver&& o) noexcept;
  LidarUdpReceiver(const LidarUdpReceiver&) = delete;
  ~LidarUdpReceiver();
  // Reads every pending datagram into the assembler; true if at least one scan completed
  // (the assembler then holds the newest).
  bool drain(LidarAssembler& assembler);
  int fd() const { return fd_; }
  std::uint16_t port() const { return port_; }

 private:
  LidarUdpReceiver(int fd, std::uint16_t port) : fd_(fd), port_(port) {}
  int fd_ = -1;
  std::uint16_t port_ = 0;
  std::vector<std::uint8_t> buf_ = std::vector<std::uint8_t>(65536);
};

}  // namespace swath::io
