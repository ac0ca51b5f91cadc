// Transport over a socketpair(AF_UNIX, SOCK_SEQPACKET): one struct can_frame per datagram, the
// same read/write semantics as SocketCAN (error frames with CAN_ERR_FLAG update the stats and
// are returned as RecvResult::error_frame). Used by tests and the simulator, in one process or
// across a fork (each process keeps one end).
#pragma once

#include <memory>
#include <utility>

#include "firmware_bridge/transport.hpp"

namespace swath::fw {

class SeqpacketTransport final : public Transport {
 public:
  // Takes ownership of fd (one end of a SOCK_SEQPACKET pair).
  explicit SeqpacketTransport(int fd, Clock clock = {});
  ~SeqpacketTransport() override;
  SeqpacketTransport(const SeqpacketTransport&) = delete;
  SeqpacketTransport& operator=(const SeqpacketTransport&) = delete;

  // Both ends, sharing `clock`. Null pointers if socketpair() fails (errno is kept).
  static std::pair<std::unique_ptr<SeqpacketTransport>, std::unique_ptr<SeqpacketTransport>>
  make_pair(const Clock& clock = {});
  // Just the two fds (for fork or fd passing); false if socketpair() fails.
  static bool make_fd_pair(int fds[2]);

  SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) override;
  RecvResult receive(RxFrame& out, int timeout_us = 0) override;
  const TransportStats& stats() const override { return stats_; }
  int fd() const override { return fd_; }
  std::int64_t now_us() const override;

 private:
  int fd_;
  Clock clock_;
  TransportStats stats_;
};

}  // namespace swath::fw
