#include "firmware_bridge/seqpacket_transport.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include "firmware_bridge/socket_io.hpp"

namespace swath::fw {

SeqpacketTransport::SeqpacketTransport(int fd, Clock clock) : fd_(fd), clock_(std::move(clock)) {}

SeqpacketTransport::~SeqpacketTransport() {
  if (fd_ >= 0) ::close(fd_);
}

bool SeqpacketTransport::make_fd_pair(int fds[2]) {
  return ::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) == 0;
}

std::pair<std::unique_ptr<SeqpacketTransport>, std::unique_ptr<SeqpacketTransport>>
SeqpacketTransport::make_pair(const Clock& clock) {
  int fds[2];
  if (!make_fd_pair(fds)) return {};
  return {std::make_unique<SeqpacketTransport>(fds[0], clock),
          std::make_unique<SeqpacketTransport>(fds[1], clock)};
}

std::int64_t SeqpacketTransport::now_us() const { return detail::now_on(clock_); }

SendResult SeqpacketTransport::send(const can_frame& frame, std::int64_t deadline_us) {
  return detail::send_datagram(fd_, &frame, sizeof frame, deadline_us, now_us(), stats_);
}

RecvResult SeqpacketTransport::receive(RxFrame& out, int timeout_us) {
  can_frame f{};
  RecvResult failed = RecvResult::error;
  const auto n = detail::read_datagram(
      fd_, timeout_us, [&] { return ::recv(fd_, &f, sizeof f, MSG_DONTWAIT | MSG_TRUNC); }, failed);
  if (!n) return failed;
  if (*n == 0) return RecvResult::closed;
  // A datagram of another size is not a can_frame: count it as an error, like a bus error.
  if (*n != static_cast<ssize_t>(sizeof f) || f.len > CAN_MAX_DLEN) return RecvResult::error;
  out.rx_time_us = now_us();
  return detail::accept_frame(f, out, stats_);
}

}  // namespace swath::fw
