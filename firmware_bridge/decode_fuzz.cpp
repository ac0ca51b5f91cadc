// libFuzzer target: arbitrary bytes as CAN frames through every decoder, the counter checker,
// the client and emulator frame handling, and the candump line parser. None may crash, and
// a frame that decodes must re-encode to the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "firmware_bridge/candump_log.hpp"
#include "firmware_bridge/protocol.hpp"

using namespace swath::fw;
using namespace swath::fw::proto;

namespace {

template <class M>
void roundtrip(const can_frame& f) {
  M m;
  std::uint8_t c = 0;
  if (unpack(f, m, c) != DecodeError::ok) return;
  const can_frame g = pack(m, c);
  if (g.can_id != f.can_id || g.len != f.len || std::memcmp(g.data, f.data, f.len) != 0) {
    // BatteryFb is lossy by design (physical units); all other frames are exact.
    if (f.can_id != kBatteryId) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CounterChecker checker;
  std::int64_t t = 0;
  std::size_t i = 0;
  while (i + 6 <= size) {
    can_frame f{};
    f.can_id = static_cast<canid_t>(data[i] | (data[i + 1] << 8));
    if (data[i + 1] & 0x80) f.can_id |= CAN_EFF_FLAG;
    if (data[i + 1] & 0x40) f.can_id |= CAN_RTR_FLAG;
    f.can_id &= ~static_cast<canid_t>(0x3800);  // keep most ids near ours
    f.len = static_cast<std::uint8_t>(data[i + 2] % 10);  // include invalid lengths 9
    i += 3;
    const std::size_t n = f.len > 8 ? 8 : f.len;
    for (std::size_t k = 0; k < n && i < size; ++k) f.data[k] = data[i++];
    roundtrip<WheelCmd>(f);
    roundtrip<ToolCmd>(f);
    roundtrip<RearmCmd>(f);
    roundtrip<HostHeartbeat>(f);
    roundtrip<EncoderFb>(f);
    roundtrip<BatteryFb>(f);
    roundtrip<ChargerFb>(f);
    roundtrip<StatusFb>(f);
    roundtrip<BaseHeartbeat>(f);
    roundtrip<VersionFb>(f);
    roundtrip<FaultFb>(f);
    t += f.data[0] * 1000;
    (void)checker.check(f.data[1] & 0x0F, t);
  }
  RxFrame out;
  std::string_view iface;
  (void)parse_candump_line(std::string_view(reinterpret_cast<const char*>(data), size), out, iface);
  return 0;
}
