// A Transport decorator that holds every frame on the wire for a set delay, both directions:
// a frame sent through it reaches the inner transport `delay_s` later, a frame arriving from
// the inner transport is handed out `delay_s` after it arrived. The wire keeps the order, so a
// shorter delay (or none) set later never lets a frame overtake one still held. Frames sent
// are handed on by pump() (call it before each use of the link: the simulated robot does so
// every physics step) and by every send() and receive(). receive() only polls (a timeout is
// not waited for). The delay is the scenario's `can_delay` fault; with no delay and nothing
// held, frames pass straight through.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>

#include "firmware_bridge/transport.hpp"

namespace swath::sim {

class CanDelayTransport final : public fw::Transport {
 public:
  explicit CanDelayTransport(fw::Transport& inner) : inner_(inner) {}

  void set_delay_s(double delay_s) { delay_us_ = std::llround(std::max(0.0, delay_s) * 1e6); }
  std::uint64_t frames_delayed() const { return delayed_; }

  // Hands on the sent frames that are due.
  void pump() {
    const std::int64_t now = inner_.now_us();
    while (!tx_.empty() && tx_.front().due_us <= now) {
      // Already on the wire: the sender's deadline was met when it sent the frame.
      inner_.send(tx_.front().frame.frame, 0);
      tx_.pop_front();
    }
  }

  fw::SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) override {
    pump();
    if (delay_us_ == 0 && tx_.empty()) return inner_.send(frame, deadline_us);
    tx_.push_back({fw::RxFrame{frame, 0}, due(tx_, inner_.now_us())});
    ++delayed_;
    return fw::SendResult::sent;
  }

  fw::RecvResult receive(fw::RxFrame& out, int /*timeout_us*/ = 0) override {
    pump();
    for (;;) {
      fw::RxFrame in;
      const fw::RecvResult r = inner_.receive(in, 0);
      if (r == fw::RecvResult::error_frame) {  // the controller's own state: not on the wire
        out = in;
        return r;
      }
      if (r != fw::RecvResult::frame) break;
      if (delay_us_ == 0 && rx_.empty()) {
        out = in;
        return r;
      }
      rx_.push_back({in, due(rx_, inner_.now_us())});
      ++delayed_;
    }
    if (rx_.empty() || rx_.front().due_us > inner_.now_us()) return fw::RecvResult::timeout;
    out = rx_.front().frame;
    out.rx_time_us = rx_.front().due_us;
    rx_.pop_front();
    return fw::RecvResult::frame;
  }

  const fw::TransportStats& stats() const override { return inner_.stats(); }
  int fd() const override { return inner_.fd(); }
  std::int64_t now_us() const override { return inner_.now_us(); }

 private:
  struct Held {
    fw::RxFrame frame;
    std::int64_t due_us = 0;
  };
  // When a frame entering now leaves: after its delay, never before the one ahead of it.
  std::int64_t due(const std::deque<Held>& q, std::int64_t now_us) const {
    const std::int64_t t = now_us + delay_us_;
    return q.empty() ? t : std::max(t, q.back().due_us);
  }

  fw::Transport& inner_;
  std::int64_t delay_us_ = 0;
  std::deque<Held> tx_, rx_;
  std::uint64_t delayed_ = 0;
};

}  // namespace swath::sim
