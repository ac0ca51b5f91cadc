// SocketCAN transport for the robot (CAN_RAW). Receives only the given ids (exact-id filters:
// the mask includes CAN_EFF_FLAG|CAN_RTR_FLAG, so neither an extended id with the same low
// bits nor a remote frame gets through), plus error frames (CAN_RAW_ERR_FILTER) that update
// bus_off / error_passive / tx_timeouts. Receive timestamps come from the kernel
// (SO_TIMESTAMP) mapped onto the transport clock; kernel queue drops from SO_RXQ_OVFL.
#pragma once

#include <linux/can.h>

#include <memory>
#include <span>
#include <string>

#include "firmware_bridge/transport.hpp"

namespace swath::fw {

class SocketCanTransport final : public Transport {
 public:
  // rx_ids: standard ids, or id|CAN_EFF_FLAG for extended ones; empty = receive everything.
  // Returns null and fills *error (naming the interface and the failing call) on failure.
  static std::unique_ptr<SocketCanTransport> open(const std::string& iface,
                                                  std::span<const canid_t> rx_ids,
                                                  std::string* error, Clock clock = {});
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) override;
  RecvResult receive(RxFrame& out, int timeout_us = 0) override;
  const TransportStats& stats() const override { return stats_; }
  int fd() const override { return fd_; }
  std::int64_t now_us() const override;

 private:
  SocketCanTransport(int fd, Clock clock) : fd_(fd), clock_(std::move(clock)) {}
  int fd_;
  Clock clock_;
  TransportStats stats_;
};

}  // namespace swath::fw
