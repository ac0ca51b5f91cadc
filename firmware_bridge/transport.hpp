// One interface for the CAN link to the robot base, with two implementations: SocketCAN
// (CAN_RAW, on the robot) and a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame
// (tests, simulator, two-process runs). Code above this interface is the same for both.
// Non-blocking unless a timeout is given; never throws.
#pragma once

#include <linux/can.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace swath::fw {

struct RxFrame {
  can_frame frame{};
  std::int64_t rx_time_us = 0;   // receive timestamp (kernel timestamp where available)
};

struct TransportStats {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_dropped_deadline = 0;  // not sent because it was already late
  std::uint64_t tx_retries = 0;           // ENOBUFS / EAGAIN retried
  std::uint64_t rx_dropped = 0;           // kernel receive-queue overflows (SO_RXQ_OVFL)
  std::uint64_t error_frames = 0;
  bool bus_off = false;
  bool error_passive = false;
  std::uint64_t tx_timeouts = 0;          // CAN_ERR_TX_TIMEOUT error frames
  std::uint64_t bus_off_events = 0;       // transitions into bus-off
  std::uint64_t tx_errors = 0;            // send() failed for another reason
};

enum class SendResult : std::uint8_t { sent, late_dropped, would_block, error };
enum class RecvResult : std::uint8_t { frame, error_frame, timeout, closed, error };

// Time source of a transport, microseconds. The simulator passes its simulated clock so that
// deadlines and receive timestamps follow lockstep time; an empty Clock means
// monotonic_now_us().
using Clock = std::function<std::int64_t()>;

class Transport {
 public:
  virtual ~Transport() = default;
  // deadline_us: absolute time on the transport's clock (see now_us()) after which the frame is
  // dropped rather than sent late; 0 = no deadline.
  virtual SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) = 0;
  // timeout_us: 0 = poll, < 0 = wait forever. On error_frame, `out` holds the error frame and
  // stats() already reflect it.
  virtual RecvResult receive(RxFrame& out, int timeout_us = 0) = 0;
  virtual const TransportStats& stats() const = 0;
  virtual int fd() const = 0;  // for poll() loops
  // The transport's clock (deadlines, receive timestamps).
  virtual std::int64_t now_us() const;
};

// Monotonic clock used for deadlines and receive timestamps (CLOCK_MONOTONIC, microseconds).
std::int64_t monotonic_now_us();

}  // namespace swath::fw
