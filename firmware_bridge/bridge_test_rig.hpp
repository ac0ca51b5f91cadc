// Test fixture shared by the bridge tests: a BaseClient and a BaseEmulator in lockstep on a
// simulated clock over a real SEQPACKET socketpair, with a fault injector on the client's
// end (applied to what it sends and what it receives).
#pragma once

#include <cmath>
#include <memory>

#include "firmware_bridge/base_client.hpp"
#include "firmware_bridge/base_emulator.hpp"
#include "firmware_bridge/fault_injection.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"

namespace swath::fw::testing {

struct Rig {
  explicit Rig(BaseEmulatorConfig ecfg = {}, std::uint64_t seed = 1) {
    auto pair = SeqpacketTransport::make_pair([this] { return now_us; });
    host_end = std::move(pair.first);
    base_end = std::move(pair.second);
    FaultConfig fc;
    fc.on_send = fc.on_receive = true;
    faults = std::make_unique<FaultInjectingTransport>(*host_end, seed, fc);
    client = std::make_unique<BaseClient>(*faults);
    emulator = std::make_unique<BaseEmulator>(*base_end, ecfg);
  }
  // One 10 ms tick: the client (20 Hz wheel commands) and the base run every tick.
  void tick(double dt_s = 0.01) {
    t_s += dt_s;
    now_us = static_cast<std::int64_t>(std::llround(t_s * 1e6));
    client->step(t_s);
    emulator->step(t_s);
  }
  template <class F>
  void run_for(double duration_s, F&& each_tick) {
    const int n = static_cast<int>(std::lround(duration_s / 0.01));
    for (int i = 0; i < n; ++i) {
      tick();
      each_tick();
    }
  }
  void run_for(double duration_s) {
    run_for(duration_s, [] {});
  }
  // The blade interlock needs a fresh ToolCmd{off}, then a fresh ToolCmd{on}: the client
  // asks for off for two tool periods, then for on.
  void switch_tool_on() {
    client->set_tool(false);
    run_for(0.2);
    client->set_tool(true);
    run_for(0.05);
  }
  // A host stall: the client's next step comes gap_s after its last one (the base keeps its
  // 10 ms ticks), so a command sent at the last step and the next are gap_s apart.
  template <class F>
  void stall_host(double gap_s, F&& each_tick) {
    const int n = static_cast<int>(std::lround(gap_s / 0.01));
    for (int i = 1; i < n; ++i) {
      t_s += 0.01;
      now_us = static_cast<std::int64_t>(std::llround(t_s * 1e6));
      emulator->step(t_s);
      each_tick();
    }
    tick();
    each_tick();
  }

  double t_s = 0.0;
  std::int64_t now_us = 0;
  std::unique_ptr<SeqpacketTransport> host_end, base_end;
  std::unique_ptr<FaultInjectingTransport> faults;
  std::unique_ptr<BaseClient> client;
  std::unique_ptr<BaseEmulator> emulator;
};

}  // namespace swath::fw::testing
