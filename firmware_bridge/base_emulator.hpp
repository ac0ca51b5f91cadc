// The base MCU, emulated: the base firmware (firmware/swath_fw_base.c, the C code that is
// flashed) running on simulated hardware on the far side of the CAN transport. The firmware
// does everything the protocol asks of the base (PROTOCOL.md, "What each side does"): the E2E
// checks of host frames, the command watchdog, the fault latches and the operator reset, the
// blade interlock, telemetry and the boot sequence. This wrapper is the hardware only: the CAN
// controller (the transport), wheel motor drivers that ramp to the firmware's set-points and
// count encoder ticks, a battery that discharges with motor and tool load and charges on the
// charger contacts, the tool output, the fault inputs (e-stop, motor fault, lift, tilt,
// bumper), the operator's reset button and the millisecond clock.
//
// step(t_s) first runs the firmware's timed tasks that fell due since the previous step (each
// at its own millisecond, the motors advanced to it), then reads every received frame at t_s
// and runs what is due then. Call it at least every 10 ms of (simulated) time for feedback at
// its nominal rates. The input setters take effect at once (the firmware samples the inputs:
// a new fault latches and is reported immediately, a press of the reset button acts).
#pragma once

#include <cstdint>
#include <numbers>

#include "firmware_bridge/firmware/swath_fw_base.h"
#include "firmware_bridge/protocol.hpp"
#include "firmware_bridge/transport.hpp"

namespace swath::fw {

struct BaseEmulatorConfig {
  double wheel_radius_m = 0.10;
  int ticks_per_rev = 1024;
  // The firmware's limits (whole mm/s, mm/s^2, ms and micro-radians on the base).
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
  // The simulated battery and charger.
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

// The firmware's counters (swath_fw_stats), widened.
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
  // Throws std::invalid_argument for a configuration the firmware refuses.
  explicit BaseEmulator(Transport& transport, BaseEmulatorConfig config = {});
  BaseEmulator(const BaseEmulator&) = delete;  // the firmware holds a pointer to its hardware
  BaseEmulator& operator=(const BaseEmulator&) = delete;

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
  bool tool_on() const { return tool_out_; }  // the tool output as the firmware drives it
  bool faulted() const;
  std::uint8_t fault_bits() const;
  proto::BaseState base_state() const;
  double soc() const { return soc_; }
  double battery_voltage_v() const;
  double battery_current_a() const { return current_a_; }  // + = discharging
  proto::ChargeState charge_state() const;
  BaseEmulatorStats stats() const;

 private:
  // The hardware hooks the firmware calls (swath_fw_hw), ctx = this.
  static std::uint32_t hw_millis(void* ctx);
  static swath_fw_rx_result hw_can_receive(void* ctx, swath_fw_frame* out);
  static int hw_can_send(void* ctx, const swath_fw_frame* f, std::uint32_t timeout_ms);
  static void hw_set_wheels(void* ctx, std::int16_t left_mm_s, std::int16_t right_mm_s,
                            std::uint32_t ramp_mm_s2);
  static void hw_set_tool(void* ctx, std::uint8_t on);
  static void hw_read_encoders(void* ctx, std::int32_t* left, std::int32_t* right);
  static void hw_read_inputs(void* ctx, swath_fw_inputs* out);
  static void hw_read_power(void* ctx, swath_fw_power* out);

  void inputs_changed() { swath_fw_inputs_changed(&fw_); }
  void poll_at(std::int64_t t_ms, bool receive);
  void advance_to(double t_s);
  void advance(double dt_s);

  Transport& transport_;
  BaseEmulatorConfig cfg_;
  swath_fw_base fw_{};

  bool started_ = false;
  bool rx_open_ = false;         // frames reach the firmware only at a step's own time
  std::int64_t clock_ms_ = 0;    // the base's millisecond clock
  double model_t_s_ = 0.0;       // the motor and battery models' time

  // Motor drivers: set-points and ramp from the firmware.
  double target_left_mps_ = 0.0, target_right_mps_ = 0.0;
  double ramp_mps2_ = 0.0;
  double v_left_mps_ = 0.0, v_right_mps_ = 0.0;
  double ticks_left_ = 0.0, ticks_right_ = 0.0;
  bool tool_out_ = false;

  // Inputs.
  bool estop_input_ = false, motor_fault_input_ = false, charger_contact_ = false;
  bool lift_input_ = false, bumper_input_ = false, reset_input_ = false;
  std::int32_t tilt_urad_ = 0;

  double soc_;
  double current_a_ = 0.0;
};

}  // namespace swath::fw
