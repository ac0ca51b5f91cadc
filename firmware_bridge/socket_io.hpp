// Socket plumbing shared by the two socket transports (not a public API).
#pragma once

#include <cstddef>
#include <cstdint>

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

}  // namespace swath::fw::detail
