// The host C++ codec (protocol.hpp) against the golden frame vectors
// (firmware/golden_frames.txt): every frame decodes to the fields written beside it and those
// fields encode to the same bytes; every frame marked reject is refused for the reason given.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "firmware_bridge/protocol.hpp"

namespace swath::fw::proto {
namespace {

using Fields = std::map<std::string, double>;  // DBC signal name -> physical value

struct Vector {
  int line = 0;
  can_frame frame{};
  std::string message;
  std::string reject;  // empty: a frame to accept
  Fields fields;
};

std::vector<Vector> load_vectors() {
  const std::string path = std::string(SWATH_SOURCE_DIR) + "/firmware_bridge/firmware/golden_frames.txt";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::vector<Vector> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    Vector v;
    v.line = n;
    std::istringstream s(line);
    unsigned id = 0, dlc = 0;
    s >> std::hex >> id >> std::dec >> dlc;
    v.frame.can_id = id;
    v.frame.len = static_cast<std::uint8_t>(dlc);
    for (unsigned i = 0; i < dlc && i < 8; ++i) {
      unsigned b = 0;
      s >> std::hex >> b;
      v.frame.data[i] = static_cast<std::uint8_t>(b);
    }
    std::string bar;
    s >> std::dec >> bar >> v.message;
    EXPECT_TRUE(s && bar == "|" && dlc <= 8) << path << ":" << n << ": unparsed: " << line;
    for (std::string kv; s >> kv;) {
      const std::size_t eq = kv.find('=');
      if (kv.rfind("reject=", 0) == 0) {
        v.reject = kv.substr(7);
      } else if (eq != std::string::npos) {
        v.fields[kv.substr(0, eq)] = std::stod(kv.substr(eq + 1));
      }
    }
    out.push_back(v);
  }
  return out;
}

// One message: decode to DBC fields, encode back from them.
struct Codec {
  std::function<DecodeError(const can_frame&, Fields&)> decode;
  std::function<can_frame(const Fields&)> encode;
};

template <class M>
Codec codec(std::function<void(const M&, Fields&)> to_fields, std::function<M(const Fields&)> from_fields) {
  Codec c;
  c.decode = [to_fields](const can_frame& f, Fields& out) {
    M m;
    std::uint8_t counter = 0;
    const DecodeError e = unpack(f, m, counter);
    if (e == DecodeError::ok) {
      to_fields(m, out);
      out["Counter"] = counter;
    }
    return e;
  };
  c.encode = [from_fields](const Fields& f) {
    return pack(from_fields(f), static_cast<std::uint8_t>(f.at("Counter")));
  };
  return c;
}

std::int16_t i16(double v) { return static_cast<std::int16_t>(std::lround(v)); }
std::uint16_t u16(double v) { return static_cast<std::uint16_t>(std::lround(v)); }
std::uint8_t u8(double v) { return static_cast<std::uint8_t>(std::lround(v)); }

void add_host_codecs(std::map<std::string, Codec>& c) {
  c["WheelCmd"] = codec<WheelCmd>(
      [](const WheelCmd& m, Fields& f) { f["LeftSpeed"] = m.left_mmps, f["RightSpeed"] = m.right_mmps; },
      [](const Fields& f) { return WheelCmd{i16(f.at("LeftSpeed")), i16(f.at("RightSpeed"))}; });
  c["ToolCmd"] = codec<ToolCmd>([](const ToolCmd& m, Fields& f) { f["ToolOn"] = m.on ? 1 : 0; },
                                [](const Fields& f) { return ToolCmd{f.at("ToolOn") != 0}; });
  c["RearmCmd"] = codec<RearmCmd>([](const RearmCmd&, Fields& f) { f["RearmMagic"] = kRearmMagic; },
                                  [](const Fields&) { return RearmCmd{}; });
  c["HostHeartbeat"] = codec<HostHeartbeat>(
      [](const HostHeartbeat& m, Fields& f) { f["HostState"] = static_cast<int>(m.state); },
      [](const Fields& f) { return HostHeartbeat{static_cast<HostState>(u8(f.at("HostState")))}; });
}

void add_status_codec(std::map<std::string, Codec>& c) {
  static const char* const kBits[] = {"FaultWatchdog", "FaultCrcErrors", "FaultCounterErrors", "FaultEstop",
                                      "FaultMotor", "FaultLiftTilt", "FaultBumper"};
  c["StatusFb"] = codec<StatusFb>(
      [](const StatusFb& m, Fields& f) {
        for (int b = 0; b < 7; ++b) f[kBits[b]] = (m.fault_bits >> b) & 1;
        f["Faulted"] = m.faulted, f["ToolOn"] = m.tool_on, f["EstopInput"] = m.estop_input;
        f["CrcErrorCount"] = m.crc_errors, f["CounterErrorCount"] = m.counter_errors;
      },
      [](const Fields& f) {
        StatusFb m;
        for (int b = 0; b < 7; ++b) m.fault_bits |= static_cast<std::uint8_t>(u8(f.at(kBits[b])) << b);
        m.faulted = f.at("Faulted") != 0, m.tool_on = f.at("ToolOn") != 0, m.estop_input = f.at("EstopInput") != 0;
        m.crc_errors = u16(f.at("CrcErrorCount")), m.counter_errors = u16(f.at("CounterErrorCount"));
        return m;
      });
}

void add_base_codecs(std::map<std::string, Codec>& c) {
  c["EncoderFb"] = codec<EncoderFb>(
      [](const EncoderFb& m, Fields& f) {
        f["LeftTicks"] = m.left_ticks, f["RightTicks"] = m.right_ticks, f["BaseTime"] = m.base_time_ms * 1e-3;
      },
      [](const Fields& f) {
        return EncoderFb{i16(f.at("LeftTicks")), i16(f.at("RightTicks")), u16(f.at("BaseTime") * 1e3)};
      });
  c["BatteryFb"] = codec<BatteryFb>(
      [](const BatteryFb& m, Fields& f) { f["Voltage"] = m.voltage_v, f["Current"] = m.current_a, f["SoC"] = m.soc * 100; },
      [](const Fields& f) { return BatteryFb{f.at("Voltage"), f.at("Current"), f.at("SoC") / 100}; });
  c["ChargerFb"] = codec<ChargerFb>(
      [](const ChargerFb& m, Fields& f) {
        f["ChargerContact"] = m.contact ? 1 : 0, f["ChargeState"] = static_cast<int>(m.state);
      },
      [](const Fields& f) {
        return ChargerFb{f.at("ChargerContact") != 0, static_cast<ChargeState>(u8(f.at("ChargeState")))};
      });
  c["VersionFb"] = codec<VersionFb>(
      [](const VersionFb& m, Fields& f) {
        f["FwMajor"] = m.fw_major, f["FwMinor"] = m.fw_minor, f["FwPatch"] = m.fw_patch;
        f["ProtocolMajor"] = m.protocol_major, f["ProtocolMinor"] = m.protocol_minor;
      },
      [](const Fields& f) {
        return VersionFb{u8(f.at("FwMajor")), u8(f.at("FwMinor")), u8(f.at("FwPatch")), u8(f.at("ProtocolMajor")),
                         u8(f.at("ProtocolMinor"))};
      });
  c["FaultFb"] = codec<FaultFb>(
      [](const FaultFb& m, Fields& f) {
        f["FaultEvent"] = static_cast<int>(m.event), f["FaultCode"] = static_cast<int>(m.code);
        f["LatchedFaults"] = m.latched_bits, f["BaseTime"] = m.base_time_ms * 1e-3;
      },
      [](const Fields& f) {
        return FaultFb{static_cast<FaultEvent>(u8(f.at("FaultEvent"))), static_cast<FaultCode>(u8(f.at("FaultCode"))),
                       u8(f.at("LatchedFaults")), u16(f.at("BaseTime") * 1e3)};
      });
  c["BaseHeartbeat"] = codec<BaseHeartbeat>(
      [](const BaseHeartbeat& m, Fields& f) { f["BaseState"] = static_cast<int>(m.state); },
      [](const Fields& f) { return BaseHeartbeat{static_cast<BaseState>(u8(f.at("BaseState")))}; });
}

std::map<std::string, Codec> codecs() {
  std::map<std::string, Codec> c;
  add_host_codecs(c);
  add_base_codecs(c);
  add_status_codec(c);
  return c;
}

const char* reject_name(DecodeError e) {
  switch (e) {
    case DecodeError::crc: return "crc";
    case DecodeError::wrong_dlc: return "wrong_dlc";
    case DecodeError::counter_range: return "counter_range";
    case DecodeError::bad_value: return "bad_value";
    default: return to_string(e);
  }
}

TEST(GoldenFrames, TheHostCodecDecodesAndEncodesEveryVector) {
  const std::vector<Vector> vectors = load_vectors();
  const std::map<std::string, Codec> all = codecs();
  int accepted = 0, rejected = 0;
  for (const Vector& v : vectors) {
    SCOPED_TRACE("golden_frames.txt:" + std::to_string(v.line) + " " + v.message);
    ASSERT_TRUE(all.count(v.message));
    const Codec& c = all.at(v.message);
    Fields got;
    const DecodeError e = c.decode(v.frame, got);
    if (!v.reject.empty()) {
      EXPECT_EQ(reject_name(e), v.reject);
      ++rejected;
      continue;
    }
    ASSERT_EQ(e, DecodeError::ok) << to_string(e);
    ++accepted;
    EXPECT_EQ(got.size(), v.fields.size());
    for (const auto& [name, value] : v.fields) {
      ASSERT_TRUE(got.count(name)) << name;
      EXPECT_NEAR(got.at(name), value, 1e-9) << name;
    }
    const can_frame again = c.encode(v.fields);
    EXPECT_EQ(again.can_id, v.frame.can_id);
    ASSERT_EQ(again.len, v.frame.len);
    for (int i = 0; i < v.frame.len; ++i) EXPECT_EQ(again.data[i], v.frame.data[i]) << "byte " << i;
  }
  EXPECT_EQ(accepted, 19);
  EXPECT_EQ(rejected, 10);
}

// The CRC of every accepted vector, recomputed here bit by bit from the protocol's definition
// (poly 0x1D, init 0xFF, xor 0xFF over the data id and bytes 1..dlc-1), independent of the codec.
TEST(GoldenFrames, CrcBytesFollowTheDefinition) {
  auto crc = [](const std::vector<std::uint8_t>& bytes) {
    unsigned c = 0xFF;
    for (std::uint8_t b : bytes) {
      c ^= b;
      for (int i = 0; i < 8; ++i) c = (c & 0x80) ? ((c << 1) ^ 0x1D) & 0xFF : (c << 1) & 0xFF;
    }
    return static_cast<std::uint8_t>(c ^ 0xFF);
  };
  EXPECT_EQ(crc({'1', '2', '3', '4', '5', '6', '7', '8', '9'}), 0x4B);
  for (const Vector& v : load_vectors()) {
    if (v.reject == "crc") continue;
    std::vector<std::uint8_t> bytes = {static_cast<std::uint8_t>(v.frame.can_id & 0xFF),
                                       static_cast<std::uint8_t>(v.frame.can_id >> 8)};
    for (int i = 1; i < v.frame.len; ++i) bytes.push_back(v.frame.data[i]);
    EXPECT_EQ(crc(bytes), v.frame.data[0]) << "golden_frames.txt:" << v.line;
  }
}

}  // namespace
}  // namespace swath::fw::proto
