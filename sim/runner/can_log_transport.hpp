// A Transport decorator that writes every frame passing through it (both directions) to a
// candump log, so OUT/can.log shows the bus as the base firmware saw it.
#pragma once

#include "firmware_bridge/candump_log.hpp"
#include "firmware_bridge/transport.hpp"

namespace swath::sim {

class CanLogTransport final : public fw::Transport {
 public:
  CanLogTransport(fw::Transport& inner, fw::CandumpWriter* log) : inner_(inner), log_(log) {}
  fw::SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) override {
    const fw::SendResult r = inner_.send(frame, deadline_us);
    if (log_ != nullptr && r == fw::SendResult::sent) log_->write(frame, inner_.now_us());
    return r;
  }
  fw::RecvResult receive(fw::RxFrame& out, int timeout_us = 0) override {
    const fw::RecvResult r = inner_.receive(out, timeout_us);
    if (log_ != nullptr && r == fw::RecvResult::frame) log_->write(out);
    return r;
  }
  const fw::TransportStats& stats() const override { return inner_.stats(); }
  int fd() const override { return inner_.fd(); }
  std::int64_t now_us() const override { return inner_.now_us(); }

 private:
  fw::Transport& inner_;
  fw::CandumpWriter* log_;
};

}  // namespace swath::sim
