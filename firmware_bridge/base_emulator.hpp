// The base MCU's firmware, emulated: what the simulator runs on the far side of the CAN
// transport. Wheel speed controllers with acceleration limits and encoder ticks, a battery
// that discharges with motor and tool load and charges on the charger contacts, the tool
// output, the safety inputs (e-stop, motor fault, lift, tilt, bumper, operator reset button)
// and the command watchdog: no fresh valid wheel command (CRC good AND counter advanced) for
// watchdog_timeout_s -> both wheels ramp to zero (within watchdog_stop_s), tool off, fault
// latched. Heartbeats and other frames do not feed it. Corrupt and repeated/stale frames are
// rejected and counted.
//
// Safety rules (PROTOCOL.md, "What each side does"):
// - Any latched fault (watchdog, e-stop, motor, lift/tilt, bumper) stops the wheels like the
//   watchdog and turns the tool off at once. Only an operator reset clears it: a press of the
//   reset input or a RearmCmd, refused while a fault input is still present.
// - After a reset the wheels move only once a fresh ZERO WheelCmd has arrived (the host has
//   acknowledged the stop); non-zero commands before it are counted and ignored.
// - Blade interlock: the tool output is on only while no fault is latched, the drive is
//   enabled (a fresh WheelCmd was applied since boot or the last reset) and a fresh ToolCmd{on}
//   newer than tool_timeout_s stands that followed a fresh ToolCmd{off}. A fault latch, a
//   reset, a ToolCmd resync or stale counter, a tool timeout and a host restart (HostHeartbeat
//   `starting` or resync) clear the request: the tool then needs a new off -> on.
//
// step(t_s) first reads every received frame (they take effect at t_s), then advances the
// motor and battery models to t_s, sending each feedback frame at its own period on the way.
// Call it at least every 10 ms of (simulated) time for feedback at its nominal rates. The
// input setters take effect at once (a new fault latches and is reported immediately).
#pragma once

#include <cstdint>
#include <numbers>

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
  // |tilt| beyond this latches the lift/tilt fault. IEC 60335-2-107 (robotic lawnmowers) asks
  // that the blade stop when the machine is lifted or tilted and leaves the angle to the
  // maker; robotic mowers built to it specify working slopes up to about 22 deg (40 %) and
  // stop at a tilt of 30 deg, which keeps this margin above the steepest slope mowed.
  double max_tilt_rad = std::numbers::pi / 6.0;  // 30 deg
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
  std::uint64_t rearms = 0;           // latches cleared: resets_button + resets_cmd
  std::uint64_t rearms_refused = 0;   // a reset while a fault input was still present
  std::uint64_t resets_button = 0;    // by a press of the reset input
  std::uint64_t resets_cmd = 0;       // by a RearmCmd
  std::uint64_t wheel_cmds_before_ack = 0;  // non-zero after a reset, before a zero: ignored
  std::uint64_t tool_enables = 0;     // times the tool output switched on
  std::uint64_t tool_on_ignored = 0;  // fresh ToolCmd{on} without a fresh off since the clear
  std::uint64_t tx_failed = 0;
};

class BaseEmulator {
 public:
  explicit BaseEmulator(Transport& transport, BaseEmulatorConfig config = {});

  void step(double t_s);

  // Simulator inputs. A fault input latches at once; a non-finite tilt counts as tilted.
  void set_charger_contact(bool on) { charger_contact_ = on; }
  void set_estop(bool pressed);
  void set_motor_fault(bool present);
  void set_lift(bool lifted);
  void set_tilt_rad(double tilt_rad);
  void set_bumper(bool pressed);
  // The operator's reset button: a press (rising edge) clears the latch unless a fault input
  // is still present.
  void set_reset_input(bool pressed);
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
  enum class ResetSource : std::uint8_t { button, command };

  void on_wheel_cmd(const proto::WheelCmd& m, bool fresh, double t_s);
  void on_tool_cmd(const proto::ToolCmd& m, proto::CounterVerdict v, double t_s);
  void on_host_heartbeat(const proto::HostHeartbeat& m, proto::CounterVerdict v);
  bool fault_input_present() const;
  void latch_inputs();
  void latch(std::uint8_t cause);
  void reset(ResetSource source);
  void clear_tool_request();
  void update_tool_output(double t_s);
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
  bool watchdog_armed_ = false;   // drive enabled: a command was applied since boot / reset
  bool awaiting_zero_ = false;    // after a reset: until a fresh zero WheelCmd arrives
  double last_fresh_cmd_s_ = 0.0;
  bool tool_primed_ = false;      // a fresh ToolCmd{off} arrived since the request was cleared
  bool tool_request_ = false;     // a fresh ToolCmd{on} followed it
  double last_tool_cmd_s_ = -1e9;

  // State.
  double v_left_mps_ = 0.0, v_right_mps_ = 0.0;
  double ticks_left_ = 0.0, ticks_right_ = 0.0;
  bool tool_out_ = false;
  bool faulted_ = false;
  std::uint8_t latched_bits_ = 0;
  bool crc_recent_ = false, counter_recent_ = false;
  bool estop_input_ = false, motor_fault_input_ = false, charger_contact_ = false;
  bool lift_input_ = false, tilted_ = false, bumper_input_ = false, reset_input_ = false;
  double soc_;
  double current_a_ = 0.0;

  proto::CounterChecker wheel_chk_, tool_chk_, rearm_chk_, host_hb_chk_;
  proto::CounterSender enc_ctr_, bat_ctr_, chg_ctr_, status_ctr_, hb_ctr_;
  BaseEmulatorStats stats_;
};

}  // namespace swath::fw
