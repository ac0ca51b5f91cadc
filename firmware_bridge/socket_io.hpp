// Socket plumbing shared by the two socket transports (not a public API).
#pragma once

#include <sys/types.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "firmware_bridge/transport.hpp"

namespace swath::fw::detail {

// Sends one datagram: dropped if the clock is past deadline_us (0 = none); ENOBUFS/EAGAIN are
// retried a bounded number of times, each after waiting up to 1 ms for the socket to drain.
SendResult send_datagram(int fd, const void* data, std::size_t size, std::int64_t deadline_us,
                         std::int64_t now_us, TransportStats& stats);

// Waits for the fd to become readable; timeout_us as in Transport::receive. Returns 1 when
// readable, 0 on timeout, -1 on error.
int wait_readable(int fd, int timeout_us);

std::int64_t now_on(const Clock& clock);

// The receive loop both socket transports share around their own read call: waits as
// Transport::receive's timeout_us says, calls read_one() (a non-blocking recv/recvmsg),
// retries EINTR, and returns the datagram's size, or nothing with `failed` set.
template <typename ReadOne>
std::optional<ssize_t> read_datagram(int fd, int timeout_us, ReadOne&& read_one, RecvResult& failed) {
  for (;;) {
    if (timeout_us != 0) {
      const int w = wait_readable(fd, timeout_us);
      if (w <= 0) {
        failed = w < 0 ? RecvResult::error : RecvResult::timeout;
        return std::nullopt;
      }
    }
    const ssize_t n = read_one();
    if (n >= 0) return n;
    if (errno == EINTR) continue;
    failed = (errno == EAGAIN || errno == EWOULDBLOCK) ? RecvResult::timeout : RecvResult::error;
    return std::nullopt;
  }
}

// Hands a received frame to the caller and counts it; an error frame updates the bus state.
RecvResult accept_frame(const can_frame& f, RxFrame& out, TransportStats& stats);

}  // namespace swath::fw::detail
