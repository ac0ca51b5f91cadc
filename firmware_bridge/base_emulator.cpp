#include "firmware_bridge/base_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace swath::fw {
namespace {

double approach(double v, double target, double max_change) {
  return v + std::clamp(target - v, -max_change, max_change);
}

// A physical value as the firmware's unsigned integer unit (0 for non-positive or NaN input).
std::uint32_t to_units(double value, double per_unit) {
  if (!(value > 0.0)) return 0;
  const double u = std::round(value / per_unit);
  return u >= 4.0e9 ? 4'000'000'000u : static_cast<std::uint32_t>(u);
}

std::int32_t to_urad(double rad) {
  if (!std::isfinite(rad)) return std::numeric_limits<std::int32_t>::max();  // a broken sensor
  const double u = std::round(rad * 1e6);
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(std::clamp(u, -kMax, kMax));
}

swath_fw_config firmware_config(const BaseEmulatorConfig& c) {
  swath_fw_config f = swath_fw_default_config();
  f.watchdog_timeout_ms = to_units(c.watchdog_timeout_s, 1e-3);
  f.watchdog_stop_ms = to_units(c.watchdog_stop_s, 1e-3);
  f.tool_timeout_ms = to_units(c.tool_timeout_s, 1e-3);
  f.max_wheel_speed_mm_s = to_units(c.max_wheel_speed_mps, 1e-3);
  f.accel_mm_s2 = to_units(c.accel_limit_mps2, 1e-3);
  f.max_tilt_urad = c.max_tilt_rad > 0.0 ? to_urad(c.max_tilt_rad) : 0;
  return f;
}

// What the firmware refused, with the values given.
std::string config_error(swath_fw_config_error e, const BaseEmulatorConfig& c) {
  switch (e) {
    case SWATH_FW_CONFIG_WATCHDOG:
      return "watchdog_timeout_s = " + std::to_string(c.watchdog_timeout_s) +
             " s, must be > 0 and below the WheelCmd resync window of " +
             std::to_string(proto::resync_after_us(proto::kWheelCmdPeriod_us) * 1e-6) + " s";
    case SWATH_FW_CONFIG_TIMES:
      return "watchdog_stop_s = " + std::to_string(c.watchdog_stop_s) + " s and tool_timeout_s = " +
             std::to_string(c.tool_timeout_s) + " s must both be >= 0.001 s";
    case SWATH_FW_CONFIG_TILT:
      return "max_tilt_rad = " + std::to_string(c.max_tilt_rad) + ", must be in (0, pi/2)";
    case SWATH_FW_CONFIG_SPEED:
      return "max_wheel_speed_mps = " + std::to_string(c.max_wheel_speed_mps) +
             " must be in (0, 32.767] and accel_limit_mps2 = " + std::to_string(c.accel_limit_mps2) +
             " > 0";
    case SWATH_FW_CONFIG_HW: return "a hardware hook is missing";
    case SWATH_FW_CONFIG_OK: break;
  }
  return "";
}

// The base's millisecond clock at t_s (floor, exact for times on a microsecond grid).
std::int64_t floor_ms(double t_s) {
  const std::int64_t us = std::llround(t_s * 1e6);
  return us >= 0 ? us / 1000 : -((-us + 999) / 1000);
}

BaseEmulatorStats widened(const swath_fw_stats& s) {
  BaseEmulatorStats o;
  o.wheel_cmds_applied = s.wheel_cmds_applied;
  o.crc_errors = s.crc_errors;
  o.counter_errors = s.counter_errors;
  o.resyncs = s.resyncs;
  o.malformed = s.malformed;
  o.watchdog_trips = s.watchdog_trips;
  o.rearms = s.rearms;
  o.rearms_refused = s.rearms_refused;
  o.resets_button = s.resets_button;
  o.resets_cmd = s.resets_cmd;
  o.wheel_cmds_before_ack = s.wheel_cmds_before_ack;
  o.tool_enables = s.tool_enables;
  o.tool_on_ignored = s.tool_on_ignored;
  o.tx_failed = s.tx_failed;
  return o;
}

}  // namespace

BaseEmulator::BaseEmulator(Transport& transport, BaseEmulatorConfig config)
    : transport_(transport), cfg_(config), soc_(std::clamp(config.initial_soc, 0.0, 1.0)) {
  swath_fw_hw hw{};
  hw.ctx = this;
  hw.millis = &BaseEmulator::hw_millis;
  hw.can_receive = &BaseEmulator::hw_can_receive;
  hw.can_send = &BaseEmulator::hw_can_send;
  hw.set_wheels = &BaseEmulator::hw_set_wheels;
  hw.set_tool = &BaseEmulator::hw_set_tool;
  hw.read_encoders = &BaseEmulator::hw_read_encoders;
  hw.read_inputs = &BaseEmulator::hw_read_inputs;
  hw.read_power = &BaseEmulator::hw_read_power;
  const swath_fw_config fc = firmware_config(config);
  const swath_fw_config_error e = swath_fw_init(&fw_, &fc, &hw);
  if (e != SWATH_FW_CONFIG_OK) throw std::invalid_argument("BaseEmulatorConfig: " + config_error(e, config));
}

// ---- hardware hooks ------------------------------------------------------------------------

std::uint32_t BaseEmulator::hw_millis(void* ctx) {
  return static_cast<std::uint32_t>(static_cast<BaseEmulator*>(ctx)->clock_ms_);
}

swath_fw_rx_result BaseEmulator::hw_can_receive(void* ctx, swath_fw_frame* out) {
  auto* self = static_cast<BaseEmulator*>(ctx);
  if (!self->rx_open_) return SWATH_FW_RX_NONE;
  RxFrame rx;
  const RecvResult r = self->transport_.receive(rx, 0);
  if (r == RecvResult::error_frame) return SWATH_FW_RX_OTHER;
  if (r != RecvResult::frame) return SWATH_FW_RX_NONE;
  const can_frame& f = rx.frame;
  std::memset(out, 0, sizeof *out);
  const bool eff = (f.can_id & CAN_EFF_FLAG) != 0;
  out->id = f.can_id & (eff ? CAN_EFF_MASK : CAN_SFF_MASK);
  out->flags = static_cast<std::uint8_t>((eff ? SWATH_FW_FRAME_EXTENDED : 0u) |
                                         ((f.can_id & CAN_RTR_FLAG) ? SWATH_FW_FRAME_RTR : 0u) |
                                         ((f.can_id & CAN_ERR_FLAG) ? SWATH_FW_FRAME_ERROR : 0u));
  out->dlc = f.len;
  std::memcpy(out->data, f.data, std::min<std::size_t>(f.len, sizeof out->data));
  return SWATH_FW_RX_FRAME;
}

int BaseEmulator::hw_can_send(void* ctx, const swath_fw_frame* f, std::uint32_t timeout_ms) {
  auto* self = static_cast<BaseEmulator*>(ctx);
  can_frame c{};
  c.can_id = f->id | ((f->flags & SWATH_FW_FRAME_EXTENDED) ? CAN_EFF_FLAG : 0u);
  c.len = std::min<std::uint8_t>(f->dlc, CAN_MAX_DLEN);
  std::memcpy(c.data, f->data, c.len);
  const std::int64_t deadline_us = self->transport_.now_us() + static_cast<std::int64_t>(timeout_ms) * 1000;
  return self->transport_.send(c, deadline_us) == SendResult::sent ? 0 : 1;
}

void BaseEmulator::hw_set_wheels(void* ctx, std::int16_t left_mm_s, std::int16_t right_mm_s,
                                 std::uint32_t ramp_mm_s2) {
  auto* self = static_cast<BaseEmulator*>(ctx);
  self->target_left_mps_ = left_mm_s * 1e-3;
  self->target_right_mps_ = right_mm_s * 1e-3;
  self->ramp_mps2_ = ramp_mm_s2 * 1e-3;
}

void BaseEmulator::hw_set_tool(void* ctx, std::uint8_t on) { static_cast<BaseEmulator*>(ctx)->tool_out_ = on != 0; }

void BaseEmulator::hw_read_encoders(void* ctx, std::int32_t* left, std::int32_t* right) {
  const auto* self = static_cast<const BaseEmulator*>(ctx);
  // A 32-bit hardware counter: the low bits of the running count.
  *left = static_cast<std::int32_t>(static_cast<std::uint32_t>(self->left_ticks()));
  *right = static_cast<std::int32_t>(static_cast<std::uint32_t>(self->right_ticks()));
}

void BaseEmulator::hw_read_inputs(void* ctx, swath_fw_inputs* out) {
  const auto* self = static_cast<const BaseEmulator*>(ctx);
  out->estop = self->estop_input_;
  out->motor_fault = self->motor_fault_input_;
  out->lift = self->lift_input_;
  out->bumper = self->bumper_input_;
  out->reset_button = self->reset_input_;
  out->charger_contact = self->charger_contact_;
  out->tilt_urad = self->tilt_urad_;
}

void BaseEmulator::hw_read_power(void* ctx, swath_fw_power* out) {
  const auto* self = static_cast<const BaseEmulator*>(ctx);
  out->voltage_mv = static_cast<std::uint16_t>(std::clamp(std::round(self->battery_voltage_v() * 1e3), 0.0, 65535.0));
  out->current_ma = static_cast<std::int32_t>(std::clamp(std::round(self->current_a_ * 1e3), -2e9, 2e9));
  out->soc_permille = static_cast<std::uint16_t>(std::lround(self->soc_ * 1000.0));
  out->charge_state = static_cast<std::uint8_t>(self->charge_state());
}

// ---- simulated hardware --------------------------------------------------------------------

void BaseEmulator::set_soc(double soc) { soc_ = std::clamp(soc, 0.0, 1.0); }

std::int64_t BaseEmulator::left_ticks() const { return static_cast<std::int64_t>(std::floor(ticks_left_)); }
std::int64_t BaseEmulator::right_ticks() const { return static_cast<std::int64_t>(std::floor(ticks_right_)); }

void BaseEmulator::set_estop(bool pressed) {
  estop_input_ = pressed;
  inputs_changed();
}
void BaseEmulator::set_motor_fault(bool present) {
  motor_fault_input_ = present;
  inputs_changed();
}
void BaseEmulator::set_lift(bool lifted) {
  lift_input_ = lifted;
  inputs_changed();
}
void BaseEmulator::set_tilt_rad(double tilt_rad) {
  tilt_urad_ = to_urad(tilt_rad);
  inputs_changed();
}
void BaseEmulator::set_bumper(bool pressed) {
  bumper_input_ = pressed;
  inputs_changed();
}
void BaseEmulator::set_reset_input(bool pressed) {
  reset_input_ = pressed;
  inputs_changed();
}

bool BaseEmulator::faulted() const { return swath_fw_faulted(&fw_) != 0; }
std::uint8_t BaseEmulator::fault_bits() const { return swath_fw_fault_bits(&fw_); }
proto::BaseState BaseEmulator::base_state() const { return static_cast<proto::BaseState>(swath_fw_state(&fw_)); }
BaseEmulatorStats BaseEmulator::stats() const { return widened(*swath_fw_get_stats(&fw_)); }

double BaseEmulator::battery_voltage_v() const {
  return cfg_.voltage_empty_v + (cfg_.voltage_full_v - cfg_.voltage_empty_v) * soc_ -
         current_a_ * cfg_.internal_resistance_ohm;
}

proto::ChargeState BaseEmulator::charge_state() const {
  if (!charger_contact_) return proto::ChargeState::not_charging;
  return soc_ >= 0.999 ? proto::ChargeState::full : proto::ChargeState::charging;
}

void BaseEmulator::advance(double dt_s) {
  if (dt_s <= 0.0) return;
  const double v0l = v_left_mps_, v0r = v_right_mps_;
  v_left_mps_ = approach(v_left_mps_, target_left_mps_, ramp_mps2_ * dt_s);
  v_right_mps_ = approach(v_right_mps_, target_right_mps_, ramp_mps2_ * dt_s);
  const double ticks_per_m = cfg_.ticks_per_rev / (2.0 * std::numbers::pi * cfg_.wheel_radius_m);
  ticks_left_ += 0.5 * (v0l + v_left_mps_) * dt_s * ticks_per_m;
  ticks_right_ += 0.5 * (v0r + v_right_mps_) * dt_s * ticks_per_m;

  const double load_a = cfg_.idle_current_a +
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

void BaseEmulator::advance_to(double t_s) {
  advance(t_s - model_t_s_);
  model_t_s_ = std::max(model_t_s_, t_s);
}

void BaseEmulator::poll_at(std::int64_t t_ms, bool receive) {
  clock_ms_ = std::max(clock_ms_, t_ms);  // the base's clock never runs backwards
  rx_open_ = receive;
  swath_fw_poll(&fw_);
  rx_open_ = false;
}

void BaseEmulator::step(double t_s) {
  const std::int64_t t_ms = floor_ms(t_s);
  if (!started_) {  // power-up: the firmware boots at the first step
    started_ = true;
    model_t_s_ = t_s;
    poll_at(t_ms, true);
    return;
  }
  // The timed tasks that fell due since the last step, each at its millisecond, with the
  // set-points as they were; the host's frames arrive at t_s.
  for (;;) {
    const std::int64_t due_ms = clock_ms_ + std::max<std::uint32_t>(1, swath_fw_ms_to_next_task(&fw_));
    if (due_ms >= t_ms) break;
    advance_to(static_cast<double>(due_ms) * 1e-3);
    poll_at(due_ms, false);
  }
  advance_to(t_s);
  poll_at(t_ms, true);
}

}  // namespace swath::fw
