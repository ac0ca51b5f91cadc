#include "firmware_bridge/base_client.hpp"

#include <algorithm>
#include <cmath>

namespace swath::fw {
namespace {

std::int16_t to_mmps(double mps, double max_mps) {
  if (!std::isfinite(mps)) return 0;
  const double c = std::clamp(mps, -max_mps, max_mps);
  return static_cast<std::int16_t>(std::lround(c * 1000.0));
}

}  // namespace

BaseClient::BaseClient(Transport& transport, BaseClientConfig config)
    : transport_(transport),
      cfg_(config),
      enc_chk_(proto::stream_checker(proto::kEncoderPeriod_us)),
      bat_chk_(proto::stream_checker(proto::kBatteryPeriod_us)),
      chg_chk_(proto::stream_checker(proto::kChargerPeriod_us)),
      status_chk_(proto::stream_checker(proto::kStatusPeriod_us)),
      hb_chk_(proto::stream_checker(proto::kBaseHeartbeatPeriod_us)),
      version_chk_(proto::stream_checker(proto::kVersionPeriod_us)),
      // Events: only an exact repeat (a replayed frame) is refused.
      fault_chk_(proto::kMaxDeltaCounter, 0) {}

void BaseClient::set_wheel_speeds(double left_mps, double right_mps) {
  const double m = std::min(cfg_.max_wheel_speed_mps, 32.0);
  wheel_cmd_.left_mmps = to_mmps(left_mps, m);
  wheel_cmd_.right_mmps = to_mmps(right_mps, m);
}

void BaseClient::set_tool(bool on) {
  if (on != tool_on_) tool_changed_ = true;  // a change goes out at the next step
  tool_on_ = on;
}

void BaseClient::rearm() { rearm_pending_ = true; }

bool BaseClient::link_ok(double t_s) const {
  return fresh(status_.heartbeat_rx_t_s, t_s, cfg_.heartbeat_timeout_s) && status_fresh(t_s) &&
         encoders_fresh(t_s) && !transport_.stats().bus_off;
}

bool BaseClient::counter_ok(proto::CounterChecker& c, std::uint8_t counter, std::int64_t t_us) {
  const proto::CounterVerdict v = c.check(counter, t_us);
  if (v == proto::CounterVerdict::resync) ++stats_.resyncs;
  if (!proto::accepted(v)) {
    ++stats_.rx_counter_errors;
    return false;
  }
  return true;
}

void BaseClient::handle(const can_frame& f, double t_s, std::int64_t t_us) {
  std::uint8_t counter = 0;
  proto::DecodeError e = proto::DecodeError::wrong_id;
  switch (f.can_id) {
    case proto::kEncoderId: {
      proto::EncoderFb m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(enc_chk_, counter, t_us)) break;
      const auto l = static_cast<std::uint16_t>(m.left_ticks);
      const auto r = static_cast<std::uint16_t>(m.right_ticks);
      if (encoders_.samples == 0) {
        encoders_.left_ticks = m.left_ticks;
        encoders_.right_ticks = m.right_ticks;
        base_time_ms_ = m.base_time_ms;
      } else {
        // Signed 16-bit differences unwrap as long as fewer than 32768 ticks (and ms) pass
        // between two received frames.
        encoders_.left_ticks += static_cast<std::int16_t>(static_cast<std::uint16_t>(l - last_enc_left_));
        encoders_.right_ticks += static_cast<std::int16_t>(static_cast<std::uint16_t>(r - last_enc_right_));
        base_time_ms_ += static_cast<std::uint16_t>(m.base_time_ms - last_enc_time_ms_);
      }
      last_enc_left_ = l;
      last_enc_right_ = r;
      last_enc_time_ms_ = m.base_time_ms;
      encoders_.base_time_s = static_cast<double>(base_time_ms_) * 1e-3;
      encoders_.rx_t_s = t_s;
      ++encoders_.samples;
      break;
    }
    case proto::kBatteryId: {
      proto::BatteryFb m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(bat_chk_, counter, t_us)) break;
      battery_ = {m.voltage_v, m.current_a, m.soc, t_s};
      break;
    }
    case proto::kChargerId: {
      proto::ChargerFb m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(chg_chk_, counter, t_us)) break;
      charger_ = {m.contact, m.state, t_s};
      break;
    }
    case proto::kStatusId: {
      proto::StatusFb m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(status_chk_, counter, t_us)) break;
      status_.fault_bits = m.fault_bits;
      status_.faulted = m.faulted;
      status_.tool_on = m.tool_on;
      status_.estop_input = m.estop_input;
      status_.crc_errors = m.crc_errors;
      status_.counter_errors = m.counter_errors;
      status_.rx_t_s = t_s;
      break;
    }
    case proto::kBaseHeartbeatId: {
      proto::BaseHeartbeat m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(hb_chk_, counter, t_us)) break;
      status_.base_state = m.state;
      status_.heartbeat_rx_t_s = t_s;
      break;
    }
    case proto::kVersionId: {
      proto::VersionFb m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(version_chk_, counter, t_us)) break;
      version_ = {m, t_s};
      break;
    }
    case proto::kFaultId: {
      proto::FaultFb m;
      e = proto::unpack(f, m, counter);
      if (e != proto::DecodeError::ok || !counter_ok(fault_chk_, counter, t_us)) break;
      fault_events_.last = m;
      ++fault_events_.received;
      fault_events_.rx_t_s = t_s;
      break;
    }
    default:
      ++stats_.rx_unknown_id;
      return;
  }
  switch (e) {
    case proto::DecodeError::ok: ++stats_.rx_ok; break;
    case proto::DecodeError::crc: ++stats_.rx_crc_errors; break;
    default: ++stats_.rx_malformed; break;
  }
}

void BaseClient::drain(double t_s) {
  const auto t_us = static_cast<std::int64_t>(std::llround(t_s * 1e6));
  RxFrame rx;
  for (int i = 0; i < cfg_.max_frames_per_step; ++i) {
    const RecvResult r = transport_.receive(rx, 0);
    if (r == RecvResult::frame) {
      handle(rx.frame, t_s, t_us);
    } else if (r == RecvResult::error_frame) {
      ++stats_.rx_error_frames;
    } else {
      break;
    }
  }
}

void BaseClient::send(const can_frame& f, double period_s) {
  // A command that cannot leave within one period is superseded by the next one.
  const std::int64_t deadline = transport_.now_us() + static_cast<std::int64_t>(period_s * 1e6);
  if (transport_.send(f, deadline) == SendResult::sent) {
    ++stats_.tx_ok;
  } else {
    ++stats_.tx_failed;
  }
}

void BaseClient::step(double t_s) {
  drain(t_s);
  if (!started_) {
    next_wheel_t_s_ = next_tool_t_s_ = next_heartbeat_t_s_ = t_s;
    started_ = true;
  }
  if (rearm_pending_) {
    send(proto::pack(proto::RearmCmd{}, rearm_ctr_.next()), cfg_.wheel_cmd_period_s);
    rearm_pending_ = false;
  }
  // Schedules advance by whole periods; after a stall they restart from now instead of
  // bursting the missed frames. Half a period of slack keeps one frame per call when
  // step() itself runs at the frame rate with scheduling jitter.
  auto due = [t_s](double& next, double period) {
    if (t_s < next - 0.5 * period) return false;
    next += period;
    if (next <= t_s) next = t_s + period;
    return true;
  };
  if (due(next_wheel_t_s_, cfg_.wheel_cmd_period_s)) {
    send(proto::pack(wheel_cmd_, wheel_ctr_.next()), cfg_.wheel_cmd_period_s);
  }
  if (tool_changed_) next_tool_t_s_ = t_s;
  tool_changed_ = false;
  if (due(next_tool_t_s_, cfg_.tool_cmd_period_s)) {
    send(proto::pack(proto::ToolCmd{tool_on_}, tool_ctr_.next()), cfg_.tool_cmd_period_s);
  }
  if (due(next_heartbeat_t_s_, cfg_.heartbeat_period_s)) {
    send(proto::pack(proto::HostHeartbeat{host_state_}, heartbeat_ctr_.next()),
         cfg_.heartbeat_period_s);
  }
  const bool ok = link_ok(t_s);
  if (was_link_ok_ && !ok) ++stats_.link_losses;
  was_link_ok_ = ok;
}

}  // namespace swath::fw
