#include "firmware_bridge/socket_io.hpp"

#include "firmware_bridge/error_frames.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <ctime>

namespace swath::fw::detail {

std::int64_t now_on(const Clock& clock) { return clock ? clock() : monotonic_now_us(); }

SendResult send_datagram(int fd, const void* data, std::size_t size, std::int64_t deadline_us,
                         std::int64_t now_us, TransportStats& stats) {
  // Few attempts: a frame that cannot go out within a couple of milliseconds is stale anyway.
  constexpr int kMaxAttempts = 4;
  for (int attempt = 0; attempt < kMaxAttempts;) {
    if (deadline_us != 0 && now_us > deadline_us) {
      ++stats.tx_dropped_deadline;
      return SendResult::late_dropped;
    }
    const ssize_t n = ::send(fd, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(size)) {
      ++stats.tx_frames;
      return SendResult::sent;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) {
      ++attempt;
      if (attempt == kMaxAttempts) break;
      ++stats.tx_retries;
      pollfd p{fd, POLLOUT, 0};
      const timespec wait{0, 1'000'000};
      ::ppoll(&p, 1, &wait, nullptr);
      continue;
    }
    ++stats.tx_errors;
    return SendResult::error;
  }
  return SendResult::would_block;
}

int wait_readable(int fd, int timeout_us) {
  pollfd p{fd, POLLIN, 0};
  timespec ts{timeout_us / 1'000'000, static_cast<long>(timeout_us % 1'000'000) * 1000};
  for (;;) {
    const int r = ::ppoll(&p, 1, timeout_us < 0 ? nullptr : &ts, nullptr);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return -1;
    return r > 0 ? 1 : 0;
  }
}

RecvResult accept_frame(const can_frame& f, RxFrame& out, TransportStats& stats) {
  out.frame = f;
  if (f.can_id & CAN_ERR_FLAG) {
    apply_error_frame(f, stats);
    return RecvResult::error_frame;
  }
  ++stats.rx_frames;
  return RecvResult::frame;
}

}  // namespace swath::fw::detail
