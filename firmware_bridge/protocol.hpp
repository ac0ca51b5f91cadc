// The swath base CAN protocol (PROTOCOL.md, swath_base.dbc): frame ids, periods, payload
// structs and their pack/unpack to struct can_frame. Used by both the robot computer
// (BaseClient) and the tests; the base firmware has its own C codec (firmware/swath_fw_proto.h),
// and both are checked against the same golden frames (firmware/golden_frames.txt). Every frame carries an AUTOSAR E2E
// profile-1 style header: byte 0 = CRC-8 (SAE J1850, poly 0x1D) over the 16-bit data id and
// bytes 1..dlc-1, byte 1 low nibble = rolling counter 0..14. unpack never trusts the input:
// it returns an error for a wrong id, dlc, flags, CRC, counter or out-of-range value.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <span>

namespace swath::fw::proto {

// Robot computer -> base.
inline constexpr canid_t kWheelCmdId = 0x100;
inline constexpr canid_t kToolCmdId = 0x101;
inline constexpr canid_t kRearmCmdId = 0x102;
inline constexpr canid_t kHostHeartbeatId = 0x10F;
// Base -> robot computer.
inline constexpr canid_t kEncoderId = 0x180;
inline constexpr canid_t kBatteryId = 0x181;
inline constexpr canid_t kChargerId = 0x182;
inline constexpr canid_t kStatusId = 0x183;
inline constexpr canid_t kVersionId = 0x184;
inline constexpr canid_t kFaultId = 0x185;   // event only: a fault latched, cleared or refused
inline constexpr canid_t kBaseHeartbeatId = 0x18F;

// Nominal periods: each is the rate actually sent and the DBC's GenMsgCycleTime.
inline constexpr std::int64_t kWheelCmdPeriod_us = 50'000;  // the executor's 20 Hz loop
inline constexpr std::int64_t kToolCmdPeriod_us = 100'000;
inline constexpr std::int64_t kHostHeartbeatPeriod_us = 100'000;
inline constexpr std::int64_t kEncoderPeriod_us = 10'000;
inline constexpr std::int64_t kBatteryPeriod_us = 100'000;
inline constexpr std::int64_t kChargerPeriod_us = 100'000;
inline constexpr std::int64_t kStatusPeriod_us = 50'000;
inline constexpr std::int64_t kVersionPeriod_us = 1'000'000;
inline constexpr std::int64_t kBaseHeartbeatPeriod_us = 100'000;

inline constexpr std::uint8_t kCounterModulo = 15;     // counter runs 0..14
// AUTOSAR E2E P1 MaxDeltaCounter: up to 4 lost frames between two accepted ones.
inline constexpr std::uint8_t kMaxDeltaCounter = 5;
// A stream silent for longer than kMaxDeltaCounter of its periods is resynchronised: past that
// the 4-bit counter cannot tell how many frames were missed.
inline constexpr std::int64_t resync_after_us(std::int64_t period_us) {
  return kMaxDeltaCounter * period_us;
}
// The base's wheel-command watchdog (BaseEmulatorConfig::watchdog_timeout_s). The WheelCmd
// resync window (250 ms) is longer, so a gap the watchdog tolerates never makes the next
// command a resync frame that would not feed it.
inline constexpr std::int64_t kWatchdogTimeout_us = 200'000;
static_assert(resync_after_us(kWheelCmdPeriod_us) > kWatchdogTimeout_us);
inline constexpr std::uint8_t kRearmMagic = 0x5A;      // byte 2 of the re-arm command

enum class DecodeError : std::uint8_t {
  ok,
  wrong_id,       // not the frame this unpack decodes (or an extended id)
  bad_flags,      // RTR or error frame
  wrong_dlc,
  crc,
  counter_range,  // 15 or reserved bits set in the counter byte
  bad_value,      // a field outside its defined values
};
const char* to_string(DecodeError e);

// Fault flag bits of StatusFb::fault_bits (and of the DBC value description).
inline constexpr std::uint8_t kFaultWatchdog = 1u << 0;      // latched: command timeout
inline constexpr std::uint8_t kFaultCrcErrors = 1u << 1;     // CRC errors since last status
inline constexpr std::uint8_t kFaultCounterErrors = 1u << 2; // counter errors since last status
inline constexpr std::uint8_t kFaultEstop = 1u << 3;         // latched: e-stop pressed
inline constexpr std::uint8_t kFaultMotor = 1u << 4;         // latched: motor driver fault
inline constexpr std::uint8_t kFaultLiftTilt = 1u << 5;      // latched: lifted or tilted
inline constexpr std::uint8_t kFaultBumper = 1u << 6;        // latched: bumper pressed
inline constexpr std::uint8_t kFaultBitsDefined = 0x7F;      // bit 7 is reserved (0)
// The bits that latch (FaultFb::latched_bits holds only these).
inline constexpr std::uint8_t kFaultBitsLatching =
    kFaultWatchdog | kFaultEstop | kFaultMotor | kFaultLiftTilt | kFaultBumper;

// FaultFb: what happened and its cause (the DBC's VAL_ tables).
enum class FaultEvent : std::uint8_t { latched = 0, cleared_button = 1, cleared_rearm = 2, reset_refused = 3 };
enum class FaultCode : std::uint8_t { none = 0, watchdog = 1, estop = 2, motor = 3, lift = 4, tilt = 5, bumper = 6 };

enum class ChargeState : std::uint8_t { not_charging = 0, charging = 1, full = 2, fault = 3 };
enum class HostState : std::uint8_t { starting = 0, running = 1, stopping = 2 };
enum class BaseState : std::uint8_t { booting = 0, armed = 1, faulted = 2 };

struct WheelCmd {
  std::int16_t left_mmps = 0;
  std::int16_t right_mmps = 0;
};
struct ToolCmd {
  bool on = false;
};
struct RearmCmd {};
struct HostHeartbeat {
  HostState state = HostState::running;
};
// Ticks and time wrap (low 16 bits of the base's running counts); the receiver unwraps them
// from consecutive frames.
struct EncoderFb {
  std::int16_t left_ticks = 0;
  std::int16_t right_ticks = 0;
  std::uint16_t base_time_ms = 0;
};
struct BatteryFb {
  double voltage_v = 0.0;   // 0.001 V resolution, 0..65.535 V
  double current_a = 0.0;   // 0.01 A, + = discharging
  double soc = 0.0;         // 0..1 in 0.005 steps
};
struct ChargerFb {
  bool contact = false;
  ChargeState state = ChargeState::not_charging;
};
struct StatusFb {
  std::uint8_t fault_bits = 0;
  bool faulted = false;        // drive disabled until re-arm
  bool tool_on = false;
  bool estop_input = false;    // the e-stop circuit is open right now
  std::uint16_t crc_errors = 0;      // saturating totals since boot
  std::uint16_t counter_errors = 0;
};
struct BaseHeartbeat {
  BaseState state = BaseState::booting;
};
struct VersionFb {
  std::uint8_t fw_major = 0, fw_minor = 0, fw_patch = 0;
  std::uint8_t protocol_major = 0, protocol_minor = 0;
};
// Sent at once on each event: a fault latched (code = its cause), a latch cleared by an
// operator reset (code none), or a reset refused (code = the fault input still present).
struct FaultFb {
  FaultEvent event = FaultEvent::latched;
  FaultCode code = FaultCode::none;
  std::uint8_t latched_bits = 0;   // kFaultBitsLatching bits after the event
  std::uint16_t base_time_ms = 0;  // the base clock at the event (EncoderFb's), wrapping
};

// CRC-8 SAE J1850: poly 0x1D, init 0xFF, final xor 0xFF ("123456789" -> 0x4B).
std::uint8_t crc8_j1850(std::span<const std::uint8_t> bytes, std::uint8_t init = 0xFF);
// The E2E CRC of a frame: over data id (low byte, high byte; the data id is the CAN id) then
// data[1..dlc-1].
std::uint8_t e2e_crc(canid_t data_id, const std::uint8_t* data, std::size_t dlc);

can_frame pack(const WheelCmd& m, std::uint8_t counter);
can_frame pack(const ToolCmd& m, std::uint8_t counter);
can_frame pack(const RearmCmd& m, std::uint8_t counter);
can_frame pack(const HostHeartbeat& m, std::uint8_t counter);
can_frame pack(const EncoderFb& m, std::uint8_t counter);
can_frame pack(const BatteryFb& m, std::uint8_t counter);
can_frame pack(const ChargerFb& m, std::uint8_t counter);
can_frame pack(const StatusFb& m, std::uint8_t counter);
can_frame pack(const BaseHeartbeat& m, std::uint8_t counter);
can_frame pack(const VersionFb& m, std::uint8_t counter);
can_frame pack(const FaultFb& m, std::uint8_t counter);

DecodeError unpack(const can_frame& f, WheelCmd& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, ToolCmd& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, RearmCmd& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, HostHeartbeat& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, EncoderFb& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, BatteryFb& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, ChargerFb& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, StatusFb& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, BaseHeartbeat& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, VersionFb& out, std::uint8_t& counter);
DecodeError unpack(const can_frame& f, FaultFb& out, std::uint8_t& counter);

// Sender side of the rolling counter: 0, 1, ..., 14, 0, ...
class CounterSender {
 public:
  std::uint8_t next() {
    const std::uint8_t c = value_;
    value_ = static_cast<std::uint8_t>((value_ + 1) % kCounterModulo);
    return c;
  }

 private:
  std::uint8_t value_ = 0;
};

enum class CounterVerdict : std::uint8_t {
  fresh,      // advanced by 1..max_delta since the last accepted frame
  resync,     // first frame, or first after a silence longer than resync_after: accepted
  repeated,   // same counter as the last frame: rejected
  stale,      // went backwards or jumped too far: rejected, counter re-anchored
};
inline bool accepted(CounterVerdict v) {
  return v == CounterVerdict::fresh || v == CounterVerdict::resync;
}

// Receiver side of the rolling counter (AUTOSAR E2E P1 MaxDeltaCounter semantics, plus a
// resync after silence so a restarted sender is not locked out).
class CounterChecker {
 public:
  explicit CounterChecker(std::uint8_t max_delta = 5, std::int64_t resync_after_us = 500'000)
      : max_delta_(max_delta), resync_after_us_(resync_after_us) {}
  CounterVerdict check(std::uint8_t counter, std::int64_t t_us);
  void reset() { have_last_ = false; }
  std::uint32_t lost_frames() const { return lost_; }  // gaps inside accepted sequences

 private:
  std::uint8_t max_delta_;
  std::int64_t resync_after_us_;
  bool have_last_ = false;
  std::uint8_t last_ = 0;
  std::int64_t last_t_us_ = 0;
  std::uint32_t lost_ = 0;
};

// The checker for a stream sent every period_us (both ends use it for every cyclic frame).
inline CounterChecker stream_checker(std::int64_t period_us) {
  return CounterChecker(kMaxDeltaCounter, resync_after_us(period_us));
}

}  // namespace swath::fw::proto
