// A Transport decorator that damages traffic on purpose: drops or corrupts a fraction of the
// frames (deterministic for a seed) or silences the link. It sits between a sender and the
// real transport in tests and simulator scenarios ("5 % dropped", "1 s silence").
#pragma once

#include <cstdint>

#include "firmware_bridge/transport.hpp"

namespace swath::fw {

struct FaultConfig {
  double drop_fraction = 0.0;     // of frames, 0..1
  double corrupt_fraction = 0.0;  // one random bit of the payload flipped
  bool silence = false;           // nothing passes
  bool on_send = true;            // apply to frames sent through this decorator
  bool on_receive = false;        // apply to frames received through it
};

struct FaultStats {
  std::uint64_t dropped = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t silenced = 0;
};

class FaultInjectingTransport final : public Transport {
 public:
  FaultInjectingTransport(Transport& inner, std::uint64_t seed, FaultConfig config = {})
      : inner_(inner), rng_(seed ? seed : 0x9E3779B97F4A7C15ull), cfg_(config) {}

  void set_config(const FaultConfig& c) { cfg_ = c; }
  const FaultConfig& config() const { return cfg_; }
  void set_silence(bool on) { cfg_.silence = on; }
  const FaultStats& fault_stats() const { return fstats_; }

  // A dropped or silenced frame reports `sent`: to the sender it was lost on the wire.
  SendResult send(const can_frame& frame, std::int64_t deadline_us = 0) override;
  RecvResult receive(RxFrame& out, int timeout_us = 0) override;
  const TransportStats& stats() const override { return inner_.stats(); }
  int fd() const override { return inner_.fd(); }
  std::int64_t now_us() const override { return inner_.now_us(); }

 private:
  enum class Fate : std::uint8_t { pass, drop, corrupt };
  Fate decide();
  double uniform();
  void corrupt(can_frame& f);

  Transport& inner_;
  std::uint64_t rng_;
  FaultConfig cfg_;
  FaultStats fstats_;
};

}  // namespace swath::fw
