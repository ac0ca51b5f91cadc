// The robot computer's side of the base link, used by the executor. step(t_s) drains the
// transport, decodes and checks feedback (CRC, counter), tracks how fresh each stream is and
// sends the wheel command (20 Hz, the executor's loop rate), the tool command (10 Hz, and at
// once on change) and the host heartbeat (10 Hz), each at its DBC cycle time. A RearmCmd is
// sent only by rearm(), on the operator's deliberate reset: clearing a latched base fault is
// never a reflex of the host. No allocation, no exceptions.
#pragma once

#include <cstdint>

#include "firmware_bridge/protocol.hpp"
#include "firmware_bridge/transport.hpp"

namespace swath::fw {

struct BaseClientConfig {
  double wheel_cmd_period_s = proto::kWheelCmdPeriod_us * 1e-6;
  double tool_cmd_period_s = proto::kToolCmdPeriod_us * 1e-6;
  double heartbeat_period_s = proto::kHostHeartbeatPeriod_us * 1e-6;
  // A stream older than this is stale (a few periods of the base's send rate).
  double encoder_timeout_s = 0.05;
  double status_timeout_s = 0.25;
  double battery_timeout_s = 0.5;
  double charger_timeout_s = 0.5;
  double heartbeat_timeout_s = 0.3;
  double max_wheel_speed_mps = 2.0;  // commands are clamped to this
  int max_frames_per_step = 512;     // bound on one drain
};

// Wheel encoders, unwrapped from the 16-bit wire fields into running totals.
struct EncoderState {
  std::int64_t left_ticks = 0;
  std::int64_t right_ticks = 0;
  double base_time_s = 0.0;   // the base's clock at the sample (unwrapped), for velocity
  double rx_t_s = -1.0;       // host time it was received (step time); < 0 = never
  std::uint64_t samples = 0;
};
struct BatteryState {
  double voltage_v = 0.0;
  double current_a = 0.0;
  double soc = 0.0;
  double rx_t_s = -1.0;
};
struct ChargerState {
  bool contact = false;
  proto::ChargeState state = proto::ChargeState::not_charging;
  double rx_t_s = -1.0;
};
struct BaseStatus {
  std::uint8_t fault_bits = 0;  // proto::kFault* bits
  bool faulted = false;         // drive disabled until an operator reset
  bool tool_on = false;
  bool estop_input = false;
  std::uint16_t crc_errors = 0;      // the base's counts of our bad frames
  std::uint16_t counter_errors = 0;
  proto::BaseState base_state = proto::BaseState::booting;  // from the base heartbeat
  double rx_t_s = -1.0;
  double heartbeat_rx_t_s = -1.0;
};

// The base firmware's version (VersionFb, every second and at its boot).
struct BaseVersion {
  proto::VersionFb version;
  double rx_t_s = -1.0;  // < 0 = never received
};
// The base's fault events (FaultFb: a latch, a cleared latch, a refused reset), the last one
// and how many were received.
struct BaseFaultEvents {
  proto::FaultFb last;
  std::uint64_t received = 0;
  double rx_t_s = -1.0;
};

struct BaseClientStats {
  std::uint64_t rx_ok = 0;
  std::uint64_t rx_crc_errors = 0;
  std::uint64_t rx_counter_errors = 0;   // repeated or stale counters
  std::uint64_t rx_malformed = 0;        // wrong dlc, counter range, field range
  std::uint64_t rx_unknown_id = 0;
  std::uint64_t rx_error_frames = 0;
  std::uint64_t resyncs = 0;             // a stream accepted again after a silence
  std::uint64_t tx_ok = 0;
  std::uint64_t tx_failed = 0;           // late, would block or error
  std::uint64_t link_losses = 0;         // link_ok went from true to false (seen in step)
};

class BaseClient {
 public:
  explicit BaseClient(Transport& transport, BaseClientConfig config = {});

  // Desired wheel surface speeds; clamped to ±max_wheel_speed_mps, sent at the next due step.
  void set_wheel_speeds(double left_mps, double right_mps);
  // The base switches the tool on only after a fresh off then a fresh on since boot, the last
  // fault or reset and the last host restart: to start the tool, ask for off for at least
  // two tool periods (0.2 s), then for on.
  void set_tool(bool on);
  // The operator's reset (`swath-exec reset`), the only way a RearmCmd is sent: asks the base
  // to clear its latched fault (sent once, at the next step); never call it automatically.
  // The base refuses while the e-stop, a motor fault, lift/tilt or the bumper is present,
  // and the frame can be lost: status().faulted tells, a status period later. After the
  // reset the base applies wheel speeds only once it has received a zero command, and the
  // tool needs a new off -> on: the reset starts nothing by itself.
  void rearm();
  void set_host_state(proto::HostState s) { host_state_ = s; }

  void step(double t_s);

  const EncoderState& encoders() const { return encoders_; }
  const BatteryState& battery() const { return battery_; }
  const ChargerState& charger() const { return charger_; }
  const BaseStatus& status() const { return status_; }
  const BaseVersion& version() const { return version_; }
  const BaseFaultEvents& fault_events() const { return fault_events_; }
  const BaseClientStats& stats() const { return stats_; }
  const TransportStats& transport_stats() const { return transport_.stats(); }

  bool encoders_fresh(double t_s) const { return fresh(encoders_.rx_t_s, t_s, cfg_.encoder_timeout_s); }
  bool battery_fresh(double t_s) const { return fresh(battery_.rx_t_s, t_s, cfg_.battery_timeout_s); }
  bool charger_fresh(double t_s) const { return fresh(charger_.rx_t_s, t_s, cfg_.charger_timeout_s); }
  bool status_fresh(double t_s) const { return fresh(status_.rx_t_s, t_s, cfg_.status_timeout_s); }
  // The base is talking to us: heartbeat, status and encoders all fresh, bus not off.
  bool link_ok(double t_s) const;
  // Drive usable: link ok and no latched fault.
  bool drive_ready(double t_s) const { return link_ok(t_s) && !status_.faulted; }

 private:
  static bool fresh(double rx_t_s, double t_s, double timeout_s) {
    return rx_t_s >= 0.0 && t_s - rx_t_s <= timeout_s;
  }
  void drain(double t_s);
  void handle(const can_frame& f, double t_s, std::int64_t t_us);
  void send(const can_frame& f, double period_s);
  bool counter_ok(proto::CounterChecker& c, std::uint8_t counter, std::int64_t t_us);

  Transport& transport_;
  BaseClientConfig cfg_;
  proto::WheelCmd wheel_cmd_{};
  bool tool_on_ = false;
  bool rearm_pending_ = false;
  bool tool_changed_ = false;
  proto::HostState host_state_ = proto::HostState::running;

  double next_wheel_t_s_ = 0.0;
  double next_tool_t_s_ = 0.0;
  double next_heartbeat_t_s_ = 0.0;
  bool started_ = false;
  bool was_link_ok_ = false;

  proto::CounterSender wheel_ctr_, tool_ctr_, rearm_ctr_, heartbeat_ctr_;
  proto::CounterChecker enc_chk_, bat_chk_, chg_chk_, status_chk_, hb_chk_, version_chk_, fault_chk_;
  std::uint16_t last_enc_left_ = 0, last_enc_right_ = 0, last_enc_time_ms_ = 0;
  std::int64_t base_time_ms_ = 0;

  EncoderState encoders_;
  BatteryState battery_;
  ChargerState charger_;
  BaseStatus status_;
  BaseVersion version_;
  BaseFaultEvents fault_events_;
  BaseClientStats stats_;
};

}  // namespace swath::fw
