#include "executor/io/lidar_udp/lidar_udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace swath::io {

namespace {
template <typename T>
T get(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // the wire is little-endian, as is every target we run on
  return v;
}
template <typename T>
void put(std::vector<std::uint8_t>& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof v);
}
}  // namespace

exec::LidarPoint LidarDatagram::point(std::size_t i) const {
  const std::uint8_t* p = points.data() + i * kLidarPointBytes;
  return {get<float>(p), get<float>(p + 4), get<float>(p + 8), (p[12] & 1) != 0};
}

const char* decode_lidar_datagram(std::span<const std::uint8_t> b, LidarDatagram& out) {
  if (b.size() < kLidarHeaderBytes) return "shorter than the 24-byte header";
  if (std::memcmp(b.data(), "SWL1", 4) != 0) return "bad magic (expected SWL1)";
  const std::uint16_t count = get<std::uint16_t>(b.data() + 16);
  if (b.size() != kLidarHeaderBytes + count * kLidarPointBytes) return "length does not match the point count";
  out.scan_id = get<std::uint32_t>(b.data() + 4);
  out.stamp_us = get<std::uint64_t>(b.data() + 8);
  out.flags = get<std::uint16_t>(b.data() + 18);
  out.first_index = get<std::uint32_t>(b.data() + 20);
  out.points = b.subspan(kLidarHeaderBytes);
  for (std::size_t i = 0; i < count; ++i) {
    const exec::LidarPoint p = out.point(i);
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.z_m)) return "a point is not finite";
  }
  return "";
}

void encode_lidar_datagram(std::uint32_t scan_id, std::uint64_t stamp_us, std::uint32_t first_index, bool last,
                           std::span<const exec::LidarPoint> points, std::vector<std::uint8_t>& out) {
  out.insert(out.end(), {'S', 'W', 'L', '1'});
  put(out, scan_id);
  put(out, stamp_us);
  put(out, static_cast<std::uint16_t>(points.size()));
  put(out, static_cast<std::uint16_t>(last ? kLidarLastDatagram : 0));
  put(out, first_index);
  for (const auto& p : points) {
    put(out, p.x_m);
    put(out, p.y_m);
    put(out, p.z_m);
    out.push_back(p.hit ? 1 : 0);
  }
}

LidarAssembler::LidarAssembler(const LidarMountPose& mount, std::size_t max_points)
    : mount_(mount), c_(std::cos(mount.yaw_rad)), s_(std::sin(mount.yaw_rad)), building_(max_points), done_(max_points) {}

bool LidarAssembler::feed(std::span<const std::uint8_t> bytes) {
  ++stats_.datagrams;
  LidarDatagram d;
  if (*decode_lidar_datagram(bytes, d) != '\0') {
    ++stats_.malformed;
    return false;
  }
  // A new scan id or a gap abandons the scan being built: a partial scan would clear space
  // that was never looked at.
  if (have_scan_ && (d.scan_id != scan_id_ || d.first_index != expected_index_)) {
    ++stats_.incomplete_scans;
    have_scan_ = false;
  }
  if (!have_scan_) {
    if (d.first_index != 0) return false;  // joined mid-scan: wait for the next one
    have_scan_ = true;
    scan_id_ = d.scan_id;
    building_n_ = 0;
    expected_index_ = 0;
  }
  expected_index_ = d.first_index + static_cast<std::uint32_t>(d.count());
  for (std::size_t i = 0; i < d.count(); ++i) {
    if (building_n_ == building_.size()) {
      ++stats_.overflow;
      break;
    }
    const exec::LidarPoint p = d.point(i);
    building_[building_n_++] = {static_cast<float>(mount_.x_m + c_ * p.x_m - s_ * p.y_m),
                                static_cast<float>(mount_.y_m + s_ * p.x_m + c_ * p.y_m),
                                static_cast<float>(mount_.z_m + p.z_m), p.hit};
  }
  if ((d.flags & kLidarLastDatagram) == 0) return false;
  building_.swap(done_);
  done_n_ = building_n_;
  building_n_ = 0;
  have_scan_ = false;
  ++stats_.scans;
  return true;
}

Result<LidarUdpReceiver> LidarUdpReceiver::open(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return make_error(std::string("lidar udp: socket: ") + std::strerror(errno));
  const int big = 4 << 20;  // a whole scan in flight without loss
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd);
    return make_error("lidar udp: bind port " + std::to_string(port) + ": " + e);
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return LidarUdpReceiver(fd, ntohs(a.sin_port));
}

LidarUdpReceiver::LidarUdpReceiver(LidarUdpReceiver&& o) noexcept : fd_(o.fd_), port_(o.port_), buf_(std::move(o.buf_)) {
  o.fd_ = -1;
}
LidarUdpReceiver& LidarUdpReceiver::operator=(LidarUdpReceiver&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    port_ = o.port_;
    buf_ = std::move(o.buf_);
    o.fd_ = -1;
  }
  return *this;
}
LidarUdpReceiver::~LidarUdpReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

bool LidarUdpReceiver::drain(LidarAssembler& assembler) {
  bool any = false;
  for (;;) {
    const ssize_t n = ::recv(fd_, buf_.data(), buf_.size(), 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return any;  // EAGAIN: nothing more pending
    }
    any = assembler.feed(std::span<const std::uint8_t>(buf_.data(), static_cast<std::size_t>(n))) || any;
  }
}

}  // namespace swath::io
