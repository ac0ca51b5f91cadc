#include "firmware_bridge/base_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace swath::fw {
namespace {

constexpr double kUs = 1e-6;

double approach(double v, double target, double max_change) {
  return v + std::clamp(target - v, -max_change, max_change);
}

std::uint16_t sat16(std::uint64_t v) { return static_cast<std::uint16_t>(std::min<std::uint64_t>(v, 0xFFFF)); }

// The configuration is checked once, here: step() then runs without checks.
const BaseEmulatorConfig& validated(const BaseEmulatorConfig& c) {
  const double resync_s = proto::resync_after_us(proto::kWheelCmdPeriod_us) * 1e-6;
  if (!(c.watchdog_timeout_s > 0.0 && c.watchdog_timeout_s < resync_s)) {
    throw std::invalid_argument("BaseEmulatorConfig: watchdog_timeout_s = " +
                                std::to_string(c.watchdog_timeout_s) +
                                " s, must be > 0 and below the WheelCmd resync window of " +
                                std::to_string(resync_s) + " s");
  }
  if (!(c.watchdog_stop_s > 0.0 && c.tool_timeout_s > 0.0)) {
    throw std::invalid_argument("BaseEmulatorConfig: watchdog_stop_s = " +
                                std::to_string(c.watchdog_stop_s) + " s and tool_timeout_s = " +
                                std::to_string(c.tool_timeout_s) + " s must both be > 0");
  }
  if (!(c.max_tilt_rad > 0.0 && c.max_tilt_rad < 0.5 * std::numbers::pi)) {
    throw std::invalid_argument("BaseEmulatorConfig: max_tilt_rad = " +
                                std::to_string(c.max_tilt_rad) + ", must be in (0, pi/2)");
  }
  return c;
}

}  // namespace

BaseEmulator::BaseEmulator(Transport& transport, BaseEmulatorConfig config)
    : transport_(transport),
      cfg_(validated(config)),
      stop_decel_mps2_(std::max(config.accel_limit_mps2,
                                config.max_wheel_speed_mps / config.watchdog_stop_s)),
      soc_(std::clamp(config.initial_soc, 0.0, 1.0)),
      wheel_chk_(proto::stream_checker(proto::kWheelCmdPeriod_us)),
      tool_chk_(proto::stream_checker(proto::kToolCmdPeriod_us)),
      // Re-arm is a one-off: only an exact repeat (a replayed frame) is refused.
      rearm_chk_(proto::kMaxDeltaCounter, 0),
      host_hb_chk_(proto::stream_checker(proto::kHostHeartbeatPeriod_us)) {}

void BaseEmulator::set_soc(double soc) { soc_ = std::clamp(soc, 0.0, 1.0); }

std::int64_t BaseEmulator::left_ticks() const { return static_cast<std::int64_t>(std::floor(ticks_left_)); }
std::int64_t BaseEmulator::right_ticks() const { return static_cast<std::int64_t>(std::floor(ticks_right_)); }

void BaseEmulator::set_estop(bool pressed) {
  estop_input_ = pressed;
  latch_inputs();
}
void BaseEmulator::set_motor_fault(bool present) {
  motor_fault_input_ = present;
  latch_inputs();
}
void BaseEmulator::set_lift(bool lifted) {
  lift_input_ = lifted;
  latch_inputs();
}
void BaseEmulator::set_tilt_rad(double tilt_rad) {
  tilted_ = !(std::fabs(tilt_rad) <= cfg_.max_tilt_rad);  // NaN: tilted
  latch_inputs();
}
void BaseEmulator::set_bumper(bool pressed) {
  bumper_input_ = pressed;
  latch_inputs();
}
void BaseEmulator::set_reset_input(bool pressed) {
  const bool press = pressed && !reset_input_;
  reset_input_ = pressed;
  if (press) reset(ResetSource::button);
}

bool BaseEmulator::fault_input_present() const {
  return estop_input_ || motor_fault_input_ || lift_input_ || tilted_ || bumper_input_;
}

std::uint8_t BaseEmulator::fault_bits() const {
  std::uint8_t b = latched_bits_;
  if (crc_recent_) b |= proto::kFaultCrcErrors;
  if (counter_recent_) b |= proto::kFaultCounterErrors;
  if (estop_input_) b |= proto::kFaultEstop;
  if (motor_fault_input_) b |= proto::kFaultMotor;
  if (lift_input_ || tilted_) b |= proto::kFaultLiftTilt;
  if (bumper_input_) b |= proto::kFaultBumper;
  return b;
}

double BaseEmulator::battery_voltage_v() const {
  return cfg_.voltage_empty_v + (cfg_.voltage_full_v - cfg_.voltage_empty_v) * soc_ -
         current_a_ * cfg_.internal_resistance_ohm;
}

proto::ChargeState BaseEmulator::charge_state() const {
  if (!charger_contact_) return proto::ChargeState::not_charging;
  return soc_ >= 0.999 ? proto::ChargeState::full : proto::ChargeState::charging;
}

void BaseEmulator::latch_inputs() {
  if (estop_input_) latch(proto::kFaultEstop);
  if (motor_fault_input_) latch(proto::kFaultMotor);
  if (lift_input_ || tilted_) latch(proto::kFaultLiftTilt);
  if (bumper_input_) latch(proto::kFaultBumper);
}

void BaseEmulator::latch(std::uint8_t cause) {
  if (!faulted_ && cause == proto::kFaultWatchdog) ++stats_.watchdog_trips;
  const bool changed = !faulted_ || (latched_bits_ & cause) == 0;
  faulted_ = true;
  latched_bits_ |= cause;
  target_left_mps_ = target_right_mps_ = 0.0;
  tool_out_ = false;
  clear_tool_request();
  if (changed) send_status();  // the host learns of a new fault at once, not at the period
}

// The operator's reset: the same rule for the button and for RearmCmd. It never starts
// anything by itself: the drive waits for a zero command, the tool for a new off -> on.
void BaseEmulator::reset(ResetSource source) {
  if (!faulted_) return;  // nothing latched, nothing to clear
  if (fault_input_present()) {
    ++stats_.rearms_refused;
    return;
  }
  faulted_ = false;
  latched_bits_ = 0;
  watchdog_armed_ = false;  // armed again by the first applied command
  awaiting_zero_ = true;
  target_left_mps_ = target_right_mps_ = 0.0;
  clear_tool_request();
  ++stats_.rearms;
  ++(source == ResetSource::button ? stats_.resets_button : stats_.resets_cmd);
  send_status();
}

void BaseEmulator::clear_tool_request() {
  tool_primed_ = false;
  tool_request_ = false;
}

void BaseEmulator::send(const can_frame& f, std::int64_t period_us) {
  if (transport_.send(f, transport_.now_us() + period_us) != SendResult::sent) ++stats_.tx_failed;
}

void BaseEmulator::send_status() {
  proto::StatusFb s;
  s.fault_bits = fault_bits();
  s.faulted = faulted_;
  s.tool_on = tool_out_;
  s.estop_input = estop_input_;
  s.crc_errors = sat16(stats_.crc_errors);
  s.counter_errors = sat16(stats_.counter_errors);
  send(proto::pack(s, status_ctr_.next()), proto::kStatusPeriod_us);
  crc_recent_ = counter_recent_ = false;
}

void BaseEmulator::handle(const can_frame& f, double t_s, std::int64_t t_us) {
  std::uint8_t counter = 0;
  proto::DecodeError e = proto::DecodeError::ok;
  proto::CounterChecker* chk = nullptr;
  proto::WheelCmd wheel;
  proto::ToolCmd tool;
  proto::RearmCmd rearm;
  proto::HostHeartbeat hb;
  switch (f.can_id) {
    case proto::kWheelCmdId: e = proto::unpack(f, wheel, counter); chk = &wheel_chk_; break;
    case proto::kToolCmdId: e = proto::unpack(f, tool, counter); chk = &tool_chk_; break;
    case proto::kRearmCmdId: e = proto::unpack(f, rearm, counter); chk = &rearm_chk_; break;
    case proto::kHostHeartbeatId: e = proto::unpack(f, hb, counter); chk = &host_hb_chk_; break;
    default: return;  // not ours (a real bus carries other nodes' frames)
  }
  if (e == proto::DecodeError::crc) {
    ++stats_.crc_errors;
    crc_recent_ = true;
    return;
  }
  if (e != proto::DecodeError::ok) {
    ++stats_.malformed;
    return;
  }
  const proto::CounterVerdict v = chk->check(counter, t_us);
  if (v == proto::CounterVerdict::repeated || v == proto::CounterVerdict::stale) {
    ++stats_.counter_errors;
    counter_recent_ = true;
    if (f.can_id == proto::kToolCmdId && v == proto::CounterVerdict::stale) clear_tool_request();
    return;
  }
  if (v == proto::CounterVerdict::resync) ++stats_.resyncs;

  switch (f.can_id) {
    case proto::kWheelCmdId: on_wheel_cmd(wheel, v == proto::CounterVerdict::fresh, t_s); break;
    case proto::kToolCmdId: on_tool_cmd(tool, v, t_s); break;
    case proto::kRearmCmdId: reset(ResetSource::command); break;
    default: on_host_heartbeat(hb, v); break;  // liveness only: it does not feed the watchdog
  }
}

void BaseEmulator::on_wheel_cmd(const proto::WheelCmd& m, bool fresh, double t_s) {
  // After a silence the counter cannot prove freshness: the frame only re-anchors it.
  if (!fresh || faulted_) return;
  if (awaiting_zero_) {
    if (m.left_mmps != 0 || m.right_mmps != 0) {
      ++stats_.wheel_cmds_before_ack;  // the host has not yet acknowledged the stop
      return;
    }
    awaiting_zero_ = false;
  }
  target_left_mps_ = std::clamp(m.left_mmps * 1e-3, -cfg_.max_wheel_speed_mps, cfg_.max_wheel_speed_mps);
  target_right_mps_ = std::clamp(m.right_mmps * 1e-3, -cfg_.max_wheel_speed_mps, cfg_.max_wheel_speed_mps);
  last_fresh_cmd_s_ = t_s;
  watchdog_armed_ = true;
  ++stats_.wheel_cmds_applied;
}

void BaseEmulator::on_tool_cmd(const proto::ToolCmd& m, proto::CounterVerdict v, double t_s) {
  // A resync frame cannot prove it is new: it may be a stored "on" from before a silence.
  if (v != proto::CounterVerdict::fresh) {
    clear_tool_request();
    return;
  }
  if (faulted_) return;  // checked and counted; the reset clears the request anyway
  if (!m.on) {
    tool_primed_ = true;
    tool_request_ = false;
    return;
  }
  if (!tool_primed_) {
    ++stats_.tool_on_ignored;  // "on" without a fresh "off" since the clear
    return;
  }
  tool_request_ = true;
  last_tool_cmd_s_ = t_s;
}

void BaseEmulator::on_host_heartbeat(const proto::HostHeartbeat& m, proto::CounterVerdict v) {
  // A host (re)starting or back after a silence: whatever it asked for before is void.
  if (v == proto::CounterVerdict::resync || m.state == proto::HostState::starting) {
    clear_tool_request();
  }
}

void BaseEmulator::update_tool_output(double t_s) {
  if (tool_request_ && t_s - last_tool_cmd_s_ > cfg_.tool_timeout_s) clear_tool_request();
  const bool on = !faulted_ && watchdog_armed_ && tool_request_;
  if (on && !tool_out_) ++stats_.tool_enables;
  tool_out_ = on;
}

void BaseEmulator::drain(double t_s) {
  const auto t_us = static_cast<std::int64_t>(std::llround(t_s * 1e6));
  RxFrame rx;
  // Bounded: a flood cannot stall the control loop.
  for (int i = 0; i < 1024; ++i) {
    const RecvResult r = transport_.receive(rx, 0);
    if (r == RecvResult::frame) {
      handle(rx.frame, t_s, t_us);
    } else if (r != RecvResult::error_frame) {
      break;
    }
  }
}

void BaseEmulator::advance(double dt_s) {
  if (dt_s <= 0.0) return;
  const double a = faulted_ ? stop_decel_mps2_ : cfg_.accel_limit_mps2;
  const double v0l = v_left_mps_, v0r = v_right_mps_;
  v_left_mps_ = approach(v_left_mps_, target_left_mps_, a * dt_s);
  v_right_mps_ = approach(v_right_mps_, target_right_mps_, a * dt_s);
  const double ticks_per_m = cfg_.ticks_per_rev / (2.0 * std::numbers::pi * cfg_.wheel_radius_m);
  ticks_left_ += 0.5 * (v0l + v_left_mps_) * dt_s * ticks_per_m;
  ticks_right_ += 0.5 * (v0r + v_right_mps_) * dt_s * ticks_per_m;

  double load_a = cfg_.idle_current_a +
                  cfg_.motor_current_a_per_mps * (std::fabs(v_left_mps_) + std::fabs(v_right_mps_)) +
                  (tool_out_ ? cfg_.tool_current_a : 0.0);
  double charge_a = 0.0;
  if (charger_contact_ && soc_ < 1.0) {
    double scale = 1.0;
    if (soc_ > cfg_.charge_taper_soc) {
      scale = 1.0 - 0.9 * (soc_ - cfg_.charge_taper_soc) / (1.0 - cfg_.charge_taper_soc);
    }
    charge_a = cfg_.charge_current_a * scale;
  }
  current_a_ = load_a - charge_a;
  soc_ = std::clamp(soc_ - current_a_ * dt_s / 3600.0 / cfg_.battery_capacity_ah, 0.0, 1.0);
}

double BaseEmulator::next_event_s(double t_end) const {
  double n = std::min({t_end, next_enc_s_, next_bat_s_, next_chg_s_, next_status_s_, next_hb_s_});
  if (watchdog_armed_ && !faulted_) n = std::min(n, last_fresh_cmd_s_ + cfg_.watchdog_timeout_s);
  return std::max(n, t_s_);
}

void BaseEmulator::step(double t_s) {
  if (!started_) {
    started_ = true;
    t_s_ = t_s;
    next_enc_s_ = next_bat_s_ = next_chg_s_ = next_status_s_ = next_hb_s_ = t_s;
  }
  drain(t_s);
  latch_inputs();

  constexpr double kEps = 1e-9;
  for (;;) {
    const double tau = next_event_s(t_s);
    advance(tau - t_s_);
    t_s_ = tau;
    if (watchdog_armed_ && !faulted_ && tau - last_fresh_cmd_s_ >= cfg_.watchdog_timeout_s - kEps) {
      latch(proto::kFaultWatchdog);
    }
    update_tool_output(tau);
    if (tau + kEps >= next_enc_s_) {
      proto::EncoderFb m;
      m.left_ticks = static_cast<std::int16_t>(static_cast<std::uint16_t>(left_ticks() & 0xFFFF));
      m.right_ticks = static_cast<std::int16_t>(static_cast<std::uint16_t>(right_ticks() & 0xFFFF));
      m.base_time_ms = static_cast<std::uint16_t>(std::llround(tau * 1e3) & 0xFFFF);
      send(proto::pack(m, enc_ctr_.next()), proto::kEncoderPeriod_us);
      next_enc_s_ += proto::kEncoderPeriod_us * kUs;
    }
    if (tau + kEps >= next_bat_s_) {
      proto::BatteryFb m{battery_voltage_v(), current_a_, soc_};
      send(proto::pack(m, bat_ctr_.next()), proto::kBatteryPeriod_us);
      next_bat_s_ += proto::kBatteryPeriod_us * kUs;
    }
    if (tau + kEps >= next_chg_s_) {
      send(proto::pack(proto::ChargerFb{charger_contact_, charge_state()}, chg_ctr_.next()),
           proto::kChargerPeriod_us);
      next_chg_s_ += proto::kChargerPeriod_us * kUs;
    }
    if (tau + kEps >= next_status_s_) {
      send_status();
      next_status_s_ += proto::kStatusPeriod_us * kUs;
    }
    if (tau + kEps >= next_hb_s_) {
      const proto::BaseState s = faulted_ ? proto::BaseState::faulted : proto::BaseState::armed;
      send(proto::pack(proto::BaseHeartbeat{s}, hb_ctr_.next()), proto::kBaseHeartbeatPeriod_us);
      next_hb_s_ += proto::kBaseHeartbeatPeriod_us * kUs;
    }
    if (tau >= t_s) break;
  }
}

}  // namespace swath::fw
