#include "firmware_bridge/protocol.hpp"

#include <array>
#include <cmath>
#include <cstring>

namespace swath::fw::proto {
namespace {

constexpr std::array<std::uint8_t, 256> make_crc_table() {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) {
    std::uint8_t c = static_cast<std::uint8_t>(i);
    for (int b = 0; b < 8; ++b) {
      c = static_cast<std::uint8_t>((c & 0x80u) ? (c << 1) ^ 0x1Du : (c << 1));
    }
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint8_t, 256> kCrcTable = make_crc_table();

std::uint8_t crc8_raw(const std::uint8_t* p, std::size_t n, std::uint8_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = kCrcTable[crc ^ p[i]];
  return crc;
}

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFu);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

// Round and clamp a physical value to an integer field.
long scaled(double value, double resolution, long lo, long hi) {
  if (!std::isfinite(value)) return 0;
  const double r = std::round(value / resolution);
  if (r < static_cast<double>(lo)) return lo;
  if (r > static_cast<double>(hi)) return hi;
  return static_cast<long>(r);
}

can_frame begin(canid_t id, std::uint8_t dlc) {
  can_frame f{};
  f.can_id = id;
  f.len = dlc;
  return f;
}

can_frame finish(can_frame f, std::uint8_t counter) {
  f.data[1] = static_cast<std::uint8_t>(counter % kCounterModulo);
  f.data[0] = e2e_crc(f.can_id, f.data, f.len);
  return f;
}

// Checks everything but the payload values: id, flags, dlc, CRC, counter byte.
DecodeError check_header(const can_frame& f, canid_t id, std::uint8_t dlc,
                         std::uint8_t& counter) {
  if (f.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) return DecodeError::bad_flags;
  if (f.can_id != id) return DecodeError::wrong_id;  // also rejects CAN_EFF_FLAG ids
  if (f.len != dlc) return DecodeError::wrong_dlc;
  if (e2e_crc(id, f.data, dlc) != f.data[0]) return DecodeError::crc;
  const std::uint8_t c = f.data[1];
  if ((c & 0xF0u) != 0 || c >= kCounterModulo) return DecodeError::counter_range;
  counter = c;
  return DecodeError::ok;
}

}  // namespace

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::ok: return "ok";
    case DecodeError::wrong_id: return "wrong id";
    case DecodeError::bad_flags: return "RTR or error frame";
    case DecodeError::wrong_dlc: return "wrong dlc";
    case DecodeError::crc: return "CRC mismatch";
    case DecodeError::counter_range: return "counter out of range";
    case DecodeError::bad_value: return "field out of range";
  }
  return "?";
}

std::uint8_t crc8_j1850(std::span<const std::uint8_t> bytes, std::uint8_t init) {
  return static_cast<std::uint8_t>(crc8_raw(bytes.data(), bytes.size(), init) ^ 0xFFu);
}

std::uint8_t e2e_crc(canid_t data_id, const std::uint8_t* data, std::size_t dlc) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(data_id & 0xFFu),
                                    static_cast<std::uint8_t>((data_id >> 8) & 0xFFu)};
  std::uint8_t crc = crc8_raw(id_bytes, 2, 0xFF);
  if (dlc > 1) crc = crc8_raw(data + 1, (dlc > CAN_MAX_DLEN ? CAN_MAX_DLEN : dlc) - 1, crc);
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

// ---- pack ----------------------------------------------------------------------------------

can_frame pack(const WheelCmd& m, std::uint8_t counter) {
  can_frame f = begin(kWheelCmdId, 6);
  put_u16(f.data + 2, static_cast<std::uint16_t>(m.left_mmps));
  put_u16(f.data + 4, static_cast<std::uint16_t>(m.right_mmps));
  return finish(f, counter);
}

can_frame pack(const ToolCmd& m, std::uint8_t counter) {
  can_frame f = begin(kToolCmdId, 3);
  f.data[2] = m.on ? 1 : 0;
  return finish(f, counter);
}

can_frame pack(const RearmCmd&, std::uint8_t counter) {
  can_frame f = begin(kRearmCmdId, 3);
  f.data[2] = kRearmMagic;
  return finish(f, counter);
}

can_frame pack(const HostHeartbeat& m, std::uint8_t counter) {
  can_frame f = begin(kHostHeartbeatId, 3);
  f.data[2] = static_cast<std::uint8_t>(m.state);
  return finish(f, counter);
}

can_frame pack(const EncoderFb& m, std::uint8_t counter) {
  can_frame f = begin(kEncoderId, 8);
  put_u16(f.data + 2, static_cast<std::uint16_t>(m.left_ticks));
  put_u16(f.data + 4, static_cast<std::uint16_t>(m.right_ticks));
  put_u16(f.data + 6, m.base_time_ms);
  return finish(f, counter);
}

can_frame pack(const BatteryFb& m, std::uint8_t counter) {
  can_frame f = begin(kBatteryId, 7);
  put_u16(f.data + 2, static_cast<std::uint16_t>(scaled(m.voltage_v, 0.001, 0, 65535)));
  put_u16(f.data + 4,
          static_cast<std::uint16_t>(static_cast<std::int16_t>(
              scaled(m.current_a, 0.01, -32768, 32767))));
  f.data[6] = static_cast<std::uint8_t>(scaled(m.soc, 0.005, 0, 200));
  return finish(f, counter);
}

can_frame pack(const ChargerFb& m, std::uint8_t counter) {
  can_frame f = begin(kChargerId, 4);
  f.data[2] = m.contact ? 1 : 0;
  f.data[3] = static_cast<std::uint8_t>(m.state);
  return finish(f, counter);
}

can_frame pack(const StatusFb& m, std::uint8_t counter) {
  can_frame f = begin(kStatusId, 8);
  f.data[2] = static_cast<std::uint8_t>(m.fault_bits & kFaultBitsDefined);
  f.data[3] = static_cast<std::uint8_t>((m.faulted ? 1u : 0u) | (m.tool_on ? 2u : 0u) |
                                        (m.estop_input ? 4u : 0u));
  put_u16(f.data + 4, m.crc_errors);
  put_u16(f.data + 6, m.counter_errors);
  return finish(f, counter);
}

can_frame pack(const BaseHeartbeat& m, std::uint8_t counter) {
  can_frame f = begin(kBaseHeartbeatId, 3);
  f.data[2] = static_cast<std::uint8_t>(m.state);
  return finish(f, counter);
}

can_frame pack(const VersionFb& m, std::uint8_t counter) {
  can_frame f = begin(kVersionId, 7);
  f.data[2] = m.fw_major;
  f.data[3] = m.fw_minor;
  f.data[4] = m.fw_patch;
  f.data[5] = m.protocol_major;
  f.data[6] = m.protocol_minor;
  return finish(f, counter);
}

can_frame pack(const FaultFb& m, std::uint8_t counter) {
  can_frame f = begin(kFaultId, 7);
  f.data[2] = static_cast<std::uint8_t>(m.event);
  f.data[3] = static_cast<std::uint8_t>(m.code);
  f.data[4] = static_cast<std::uint8_t>(m.latched_bits & kFaultBitsLatching);
  put_u16(f.data + 5, m.base_time_ms);
  return finish(f, counter);
}

// ---- unpack --------------------------------------------------------------------------------

DecodeError unpack(const can_frame& f, WheelCmd& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kWheelCmdId, 6, counter); e != DecodeError::ok) return e;
  out.left_mmps = static_cast<std::int16_t>(get_u16(f.data + 2));
  out.right_mmps = static_cast<std::int16_t>(get_u16(f.data + 4));
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, ToolCmd& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kToolCmdId, 3, counter); e != DecodeError::ok) return e;
  if (f.data[2] > 1) return DecodeError::bad_value;
  out.on = f.data[2] == 1;
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, RearmCmd&, std::uint8_t& counter) {
  if (auto e = check_header(f, kRearmCmdId, 3, counter); e != DecodeError::ok) return e;
  if (f.data[2] != kRearmMagic) return DecodeError::bad_value;
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, HostHeartbeat& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kHostHeartbeatId, 3, counter); e != DecodeError::ok) return e;
  if (f.data[2] > static_cast<std::uint8_t>(HostState::stopping)) return DecodeError::bad_value;
  out.state = static_cast<HostState>(f.data[2]);
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, EncoderFb& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kEncoderId, 8, counter); e != DecodeError::ok) return e;
  out.left_ticks = static_cast<std::int16_t>(get_u16(f.data + 2));
  out.right_ticks = static_cast<std::int16_t>(get_u16(f.data + 4));
  out.base_time_ms = get_u16(f.data + 6);
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, BatteryFb& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kBatteryId, 7, counter); e != DecodeError::ok) return e;
  if (f.data[6] > 200) return DecodeError::bad_value;
  out.voltage_v = get_u16(f.data + 2) * 0.001;
  out.current_a = static_cast<std::int16_t>(get_u16(f.data + 4)) * 0.01;
  out.soc = f.data[6] * 0.005;
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, ChargerFb& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kChargerId, 4, counter); e != DecodeError::ok) return e;
  if (f.data[2] > 1 || f.data[3] > static_cast<std::uint8_t>(ChargeState::fault)) {
    return DecodeError::bad_value;
  }
  out.contact = f.data[2] == 1;
  out.state = static_cast<ChargeState>(f.data[3]);
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, StatusFb& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kStatusId, 8, counter); e != DecodeError::ok) return e;
  if ((f.data[2] & ~kFaultBitsDefined) != 0 || (f.data[3] & 0xF8u) != 0) return DecodeError::bad_value;
  out.fault_bits = f.data[2];
  out.faulted = (f.data[3] & 1u) != 0;
  out.tool_on = (f.data[3] & 2u) != 0;
  out.estop_input = (f.data[3] & 4u) != 0;
  out.crc_errors = get_u16(f.data + 4);
  out.counter_errors = get_u16(f.data + 6);
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, BaseHeartbeat& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kBaseHeartbeatId, 3, counter); e != DecodeError::ok) return e;
  if (f.data[2] > static_cast<std::uint8_t>(BaseState::faulted)) return DecodeError::bad_value;
  out.state = static_cast<BaseState>(f.data[2]);
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, VersionFb& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kVersionId, 7, counter); e != DecodeError::ok) return e;
  out = VersionFb{f.data[2], f.data[3], f.data[4], f.data[5], f.data[6]};
  return DecodeError::ok;
}

DecodeError unpack(const can_frame& f, FaultFb& out, std::uint8_t& counter) {
  if (auto e = check_header(f, kFaultId, 7, counter); e != DecodeError::ok) return e;
  if (f.data[2] > static_cast<std::uint8_t>(FaultEvent::reset_refused) ||
      f.data[3] > static_cast<std::uint8_t>(FaultCode::bumper) || (f.data[4] & ~kFaultBitsLatching) != 0) {
    return DecodeError::bad_value;
  }
  out.event = static_cast<FaultEvent>(f.data[2]);
  out.code = static_cast<FaultCode>(f.data[3]);
  out.latched_bits = f.data[4];
  out.base_time_ms = get_u16(f.data + 5);
  return DecodeError::ok;
}

CounterVerdict CounterChecker::check(std::uint8_t counter, std::int64_t t_us) {
  const bool gap = have_last_ && t_us - last_t_us_ > resync_after_us_;
  const std::uint8_t prev = last_;
  const bool first = !have_last_;
  last_t_us_ = t_us;
  if (!first && counter == prev) return CounterVerdict::repeated;
  last_ = counter;
  have_last_ = true;
  if (first || gap) return CounterVerdict::resync;
  const int delta = (counter + kCounterModulo - prev) % kCounterModulo;
  if (delta > max_delta_) return CounterVerdict::stale;
  lost_ += static_cast<std::uint32_t>(delta - 1);
  return CounterVerdict::fresh;
}

}  // namespace swath::fw::proto
