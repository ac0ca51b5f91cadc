#include "firmware_bridge/socketcan_transport.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "firmware_bridge/socket_io.hpp"

namespace swath::fw {
namespace {

std::int64_t realtime_now_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

bool fail(std::string* error, const std::string& iface, const char* what, int fd) {
  if (error) *error = "SocketCAN " + iface + ": " + what + ": " + std::strerror(errno);
  if (fd >= 0) ::close(fd);
  return false;
}

}  // namespace

std::unique_ptr<SocketCanTransport> SocketCanTransport::open(const std::string& iface,
                                                             std::span<const canid_t> rx_ids,
                                                             std::string* error, Clock clock) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    if (error) *error = "SocketCAN: bad interface name '" + iface + "'";
    return nullptr;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    fail(error, iface, "socket(PF_CAN, CAN_RAW)", -1);
    return nullptr;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    fail(error, iface, "SIOCGIFINDEX", fd);
    return nullptr;
  }
  if (!rx_ids.empty()) {
    // Start-up only: the filter list is built once.
    std::vector<can_filter> filters;
    filters.reserve(rx_ids.size());
    for (canid_t id : rx_ids) {
      const bool eff = (id & CAN_EFF_FLAG) != 0;
      filters.push_back({eff ? ((id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (id & CAN_SFF_MASK),
                         (eff ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG});
    }
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) < 0) {
      fail(error, iface, "CAN_RAW_FILTER", fd);
      return nullptr;
    }
  }
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF |
                                  CAN_ERR_RESTARTED | CAN_ERR_PROT | CAN_ERR_ACK |
                                  CAN_ERR_BUSERROR;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0) {
    fail(error, iface, "CAN_RAW_ERR_FILTER", fd);
    return nullptr;
  }
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    fail(error, iface, "SO_TIMESTAMP", fd);
    return nullptr;
  }
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    fail(error, iface, "SO_RXQ_OVFL", fd);
    return nullptr;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    fail(error, iface, "bind", fd);
    return nullptr;
  }
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(fd, std::move(clock)));
}

SocketCanTransport::~SocketCanTransport() { ::close(fd_); }

std::int64_t SocketCanTransport::now_us() const { return detail::now_on(clock_); }

SendResult SocketCanTransport::send(const can_frame& frame, std::int64_t deadline_us) {
  return detail::send_datagram(fd_, &frame, sizeof frame, deadline_us, now_us(), stats_);
}

RecvResult SocketCanTransport::receive(RxFrame& out, int timeout_us) {
  can_frame f{};
  iovec iov{&f, sizeof f};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  RecvResult failed = RecvResult::error;
  const auto n = detail::read_datagram(
      fd_, timeout_us,
      [&] {
        // recvmsg shortens msg_controllen: reset it for every try.
        msg.msg_control = control;
        msg.msg_controllen = sizeof control;
        return ::recvmsg(fd_, &msg, MSG_DONTWAIT);
      },
      failed);
  if (!n) return failed;
  if (*n != static_cast<ssize_t>(sizeof f)) return RecvResult::error;  // CAN FD or short
  const std::int64_t now = now_us();
  out.rx_time_us = now;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMP) {
      timeval tv{};
      std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
      // Kernel stamps are CLOCK_REALTIME; keep their age and express it on our clock.
      const std::int64_t stamp_us = static_cast<std::int64_t>(tv.tv_sec) * 1'000'000 + tv.tv_usec;
      const std::int64_t age_us = realtime_now_us() - stamp_us;
      if (age_us >= 0) out.rx_time_us = now - age_us;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t dropped = 0;
      std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
      stats_.rx_dropped = dropped;  // the kernel reports the running total
    }
  }
  return detail::accept_frame(f, out, stats_);
}

}  // namespace swath::fw
