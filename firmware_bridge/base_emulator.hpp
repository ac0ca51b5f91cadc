// The base MCU's firmware, emulated: what the simulator runs on the far side of the CAN
// transport. Wheel speed controllers with acceleration limits and encoder ticks, a battery
// that discharges with motor and tool load and charges on the charger contacts, the tool
// output, the e-stop input, and the command watchdog: no fresh valid wheel command (CRC good
// AND counter advanced) for watchdog_timeout_s -> both wheels ramp to zero (within
// watchdog_stop_s), tool off, fault latched until a re-arm command. Heartbeats and other
// frames do not feed it. Corrupt and repeated/stale frames are rejected and counted.
//
// step(t_s) first reads every received frame (they take effect at t_s), then advances the
// motor and battery models to t_s, sending each feedback frame at its own period on the way.
// Call it at least every 10 ms of (simulated) time for feedback at its nominal rates.
#pragma once

#include <cstdint>

#include "firmware_bridge/protocol.hpp"
#include "firmware_bridge/transport.hpp"

namespace swath::fw {

struct BaseEmulatorConfig {
  double wheel_radius_m = 0.10;
  int ticks_per_rev = 1024;
  double max_wheel_speed_mps = 1.5;
  double accel_limit_mps2 = 1.5;
  double watchdog_timeout_s = proto::kWatchdogTimeout_us * 1e-6;  // < the WheelCmd resync window
  double watchdog_stop_s = 0.25;      // time to stop from max speed after a fault (bound: 0.3)
  double tool_timeout_s = 0.5;        // tool off without a fresh tool command
  double battery_capacity_ah = 20.0;
  double voltage_full_v = 29.4;
  double voltage_empty_v = 23.0;
  double internal_resistance_ohm = 0.05;
  double idle_current_a = 0.8;
  double motor_current_a_per_mps = 3.0;   // per wheel, at constant speed
  double tool_current_a = 10.0;
  double charge_current_a = 8.0;
  double charge_taper_soc = 0.9;          // above it the charge current falls linearly to 10 %
  double initial_soc = 1.0;
};

struct BaseEmulatorStats {
  std::uint64_t wheel_cmds_applied = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t counter_errors = 0;   // repeated or stale counters
  std::uint64_t resyncs = 0;          // first frame after a silence: anchors the counter only
  std::uint64_t malformed = 0;
  std::uint64_t watchdog_trips = 0;
  std::uint64_t rearms = 0;
  std::uint64_t rearms_refused = 0;   // e-stop or motor fault still present
  std::uint64_t tx_failed = 0;
};

class BaseEmulator {
 public:
  explicit BaseEmulator(Transport& transport, BaseEmulatorConfig config = {});

  void step(double t_s);

  // Simulator inputs.
  void set_charger_contact(bool on) { charger_contact_ = on; }
  void set_estop(bool pressed) { estop_input_ = pressed; }
  void set_motor_fault(bool present) { motor_fault_input_ = present; }
  void set_soc(double soc);

  // Wheel surface speeds after the motor model, m/s (what the vehicle model integrates).
  double left_speed_mps() const { return v_left_mps_; }
  double right_speed_mps() const { return v_right_mps_; }
  std::int64_t left_ticks() const;
  std::int64_t right_ticks() const;
  bool tool_on() const { return tool_out_; }
  bool faulted() const { return faulted_; }
  std::uint8_t fault_bits() const;
  double soc() const { return soc_; }
  double battery_voltage_v() const;
  double battery_current_a() const { return current_a_; }  // + = discharging
  proto::ChargeState charge_state() const;
  const BaseEmulatorStats& stats() const { return stats_; }

 private:
  void drain(double t_s);
  void handle(const can_frame& f, double t_s, std::int64_t t_us);
  void advance(double dt_s);
  void latch(std::uint8_t cause);
  void send(const can_frame& f, std::int64_t period_us);
  void send_status();
  double next_event_s(double t_end) const;

  Transport& transport_;
  BaseEmulatorConfig cfg_;
  double stop_decel_mps2_;

  bool started_ = false;
  double t_s_ = 0.0;
  double next_enc_s_ = 0, next_bat_s_ = 0, next_chg_s_ = 0, next_status_s_ = 0, next_hb_s_ = 0;

  // Commands.
  double target_left_mps_ = 0.0, target_right_mps_ = 0.0;
  bool watchdog_armed_ = false;   // a fresh command arrived since boot / the last re-arm
  double last_fresh_cmd_s_ = 0.0;
  bool tool_cmd_ = false;
  double last_tool_cmd_s_ = -1e9;

  // State.
  double v_left_mps_ = 0.0, v_right_mps_ = 0.0;
  double ticks_left_ = 0.0, ticks_right_ = 0.0;
  bool tool_out_ = false;
  bool faulted_ = false;
  std::uint8_t latched_bits_ = 0;
  bool crc_recent_ = false, counter_recent_ = false;
  bool estop_input_ = false, motor_fault_input_ = false, charger_contact_ = false;
  double soc_;
  double current_a_ = 0.0;

  proto::CounterChecker wheel_chk_, tool_chk_, rearm_chk_, host_hb_chk_;
  proto::CounterSender enc_ctr_, bat_ctr_, chg_ctr_, status_ctr_, hb_ctr_;
  BaseEmulatorStats stats_;
};

}  // namespace swath::fw
