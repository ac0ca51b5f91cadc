// The DBC file and the codec describe the same bytes: parse swath_base.dbc with a small DBC
// reader of our own (BO_/SG_/VAL_ lines), decode frames packed by the codec through the DBC
// signal definitions and compare with the values packed, check the cycle times and send types
// against what BaseClient and the base firmware (BaseEmulator) really send, and load the file
// with python3-canmatrix (a Debian package in scripts/install-deps), an independent tool.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "firmware_bridge/base_client.hpp"
#include "firmware_bridge/base_emulator.hpp"
#include "firmware_bridge/protocol.hpp"
#include "firmware_bridge/seqpacket_transport.hpp"

namespace swath::fw::proto {
namespace {

// gtest ASSERT_* cannot be used in a function returning a value.
#define ASSERT_EQ_RET(a, b, line)            \
  do {                                        \
    if ((a) != (b)) {                         \
      ADD_FAILURE() << "unparsed: " << (line); \
      return {};                              \
    }                                         \
  } while (0)

struct Signal {
  int start = 0, length = 0;
  bool is_signed = false;
  double scale = 1, offset = 0, min = 0, max = 0;
  std::string unit;
};
struct Message {
  std::string name;
  int dlc = 0;
  std::string sender;
  std::map<std::string, Signal> signals;
  int cycle_ms = 0;                 // GenMsgCycleTime (0: not cyclic)
  std::string send_type = "Cyclic";  // GenMsgSendType, by its ENUM name
};

// BA_DEF_ BO_ "GenMsgSendType" ENUM "A","B",... ;  -> the names in index order.
std::vector<std::string> parse_enum_def(const std::string& line) {
  std::vector<std::string> names;
  std::size_t p = line.find("ENUM");
  while (p != std::string::npos) {
    const std::size_t a = line.find('"', p + 1);
    if (a == std::string::npos) break;
    const std::size_t b = line.find('"', a + 1);
    if (b == std::string::npos) break;
    names.push_back(line.substr(a + 1, b - a - 1));
    p = b;
  }
  return names;
}

// VAL_ <id> <signal> (<int> "<text>")+ ;  -> id, signal; false if malformed.
bool parse_val(const std::string& line, unsigned& id, std::string& signal) {
  char name[64] = {};
  int pos = 0;
  if (std::sscanf(line.c_str(), "VAL_ %u %63s %n", &id, name, &pos) != 2) return false;
  signal = name;
  std::size_t p = static_cast<std::size_t>(pos);
  int pairs = 0;
  for (;;) {
    while (p < line.size() && line[p] == ' ') ++p;
    if (p < line.size() && line[p] == ';') return pairs > 0;
    int value = 0, used = 0;
    if (std::sscanf(line.c_str() + p, "%d \"%n", &value, &used) != 1 || used == 0) return false;
    p += static_cast<std::size_t>(used);
    const std::size_t q = line.find('"', p);
    if (q == std::string::npos) return false;
    p = q + 1;
    ++pairs;
  }
}

std::map<unsigned, Message> load_dbc(const std::string& path, int& value_tables) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::map<unsigned, Message> msgs;
  Message* cur = nullptr;
  std::string line;
  std::vector<std::string> send_types;
  value_tables = 0;
  while (std::getline(in, line)) {
    if (line.rfind("BO_ ", 0) == 0) {
      unsigned id = 0;
      int dlc = 0;
      char name[64] = {}, sender[64] = {};
      ASSERT_EQ_RET(std::sscanf(line.c_str(), "BO_ %u %63[^:]: %d %63s", &id, name, &dlc, sender), 4, line);
      cur = &msgs[id];
      cur->name = name;
      cur->dlc = dlc;
      cur->sender = sender;
    } else if (line.rfind(" SG_ ", 0) == 0) {
      EXPECT_NE(cur, nullptr) << line;
      if (!cur) continue;
      Signal s;
      char name[64] = {}, sign = 0;
      int used = 0;
      ASSERT_EQ_RET(std::sscanf(line.c_str(), " SG_ %63s : %d|%d@1%c (%lf,%lf) [%lf|%lf] %n", name,
                                &s.start, &s.length, &sign, &s.scale, &s.offset, &s.min, &s.max, &used),
                    8, line);
      EXPECT_TRUE(sign == '+' || sign == '-') << line;
      s.is_signed = sign == '-';
      const std::size_t q0 = static_cast<std::size_t>(used);
      const std::size_t q1 = line.find('"', q0 + 1);
      EXPECT_TRUE(line[q0] == '"' && q1 != std::string::npos) << line;
      if (q1 == std::string::npos) continue;
      s.unit = line.substr(q0 + 1, q1 - q0 - 1);
      const std::string receiver = line.substr(q1 + 2);
      EXPECT_TRUE(receiver == "Host" || receiver == "Base") << line;
      EXPECT_LE(s.start + s.length, cur->dlc * 8) << cur->name << "." << name;
      cur->signals[name] = s;
    } else if (line.rfind("BA_DEF_ BO_ \"GenMsgSendType\" ENUM ", 0) == 0) {
      send_types = parse_enum_def(line);
    } else if (line.rfind("BA_ \"GenMsgCycleTime\" BO_ ", 0) == 0) {
      unsigned id = 0;
      int ms = 0;
      ASSERT_EQ_RET(std::sscanf(line.c_str(), "BA_ \"GenMsgCycleTime\" BO_ %u %d ;", &id, &ms), 2, line);
      EXPECT_TRUE(msgs.count(id)) << line;
      msgs[id].cycle_ms = ms;
    } else if (line.rfind("BA_ \"GenMsgSendType\" BO_ ", 0) == 0) {
      unsigned id = 0;
      int index = -1;
      ASSERT_EQ_RET(std::sscanf(line.c_str(), "BA_ \"GenMsgSendType\" BO_ %u %d ;", &id, &index), 2, line);
      EXPECT_TRUE(msgs.count(id)) << line;
      // An ENUM attribute's value is the index of its name in the BA_DEF_ list.
      ASSERT_EQ_RET(index >= 0 && index < static_cast<int>(send_types.size()), true, line);
      msgs[id].send_type = send_types[static_cast<std::size_t>(index)];
    } else if (line.rfind("VAL_ ", 0) == 0) {
      unsigned id = 0;
      std::string signal;
      EXPECT_TRUE(parse_val(line, id, signal)) << line;
      EXPECT_TRUE(msgs.count(id) && msgs[id].signals.count(signal)) << line;
      ++value_tables;
    }
  }
  return msgs;
}

double decode(const can_frame& f, const Signal& s) {
  std::uint64_t raw = 0;
  std::memcpy(&raw, f.data, 8);  // Intel byte order: bit n is bit n of the little-endian word
  raw = (raw >> s.start) & ((s.length == 64) ? ~0ull : ((1ull << s.length) - 1));
  double v = static_cast<double>(raw);
  if (s.is_signed && (raw >> (s.length - 1)) & 1u) v -= std::ldexp(1.0, s.length);
  return v * s.scale + s.offset;
}

class Dbc : public ::testing::Test {
 protected:
  void SetUp() override { msgs = load_dbc(std::string(SWATH_SOURCE_DIR) + "/firmware_bridge/swath_base.dbc", value_tables); }
  double sig(const can_frame& f, const std::string& name) {
    const Message& m = msgs.at(f.can_id);
    EXPECT_EQ(m.dlc, f.len) << m.name;
    EXPECT_TRUE(m.signals.count(name)) << m.name << "." << name;
    return decode(f, m.signals.at(name));
  }
  void expect_e2e(const can_frame& f, std::uint8_t counter) {
    EXPECT_EQ(sig(f, "CRC"), f.data[0]);
    EXPECT_EQ(sig(f, "Counter"), counter);
  }
  std::map<unsigned, Message> msgs;
  int value_tables = 0;
};

TEST_F(Dbc, DescribesEveryFrameOfTheCodec) {
  ASSERT_EQ(msgs.size(), 11u);
  EXPECT_EQ(value_tables, 9);
  for (canid_t id : {kWheelCmdId, kToolCmdId, kRearmCmdId, kHostHeartbeatId}) {
    EXPECT_EQ(msgs.at(id).sender, "Host");
  }
  for (canid_t id : {kEncoderId, kBatteryId, kChargerId, kStatusId, kVersionId, kFaultId, kBaseHeartbeatId}) {
    EXPECT_EQ(msgs.at(id).sender, "Base");
  }
}

// The DBC's cycle time of every frame is the codec's period, and its send type says which
// frames also go out on an event.
TEST_F(Dbc, CycleTimesAndSendTypesAreTheCodecs) {
  const std::map<canid_t, std::int64_t> period_us = {
      {kWheelCmdId, kWheelCmdPeriod_us}, {kToolCmdId, kToolCmdPeriod_us},
      {kHostHeartbeatId, kHostHeartbeatPeriod_us}, {kEncoderId, kEncoderPeriod_us},
      {kBatteryId, kBatteryPeriod_us}, {kChargerId, kChargerPeriod_us},
      {kStatusId, kStatusPeriod_us}, {kVersionId, kVersionPeriod_us},
      {kBaseHeartbeatId, kBaseHeartbeatPeriod_us}};
  for (const auto& [id, us] : period_us) {
    EXPECT_EQ(msgs.at(id).cycle_ms * 1000, us) << msgs.at(id).name;
  }
  for (canid_t id : {kRearmCmdId, kFaultId}) {  // events only
    EXPECT_EQ(msgs.at(id).cycle_ms, 0) << msgs.at(id).name;
    EXPECT_EQ(msgs.at(id).send_type, "OnEvent") << msgs.at(id).name;
  }
  EXPECT_EQ(msgs.at(kToolCmdId).send_type, "CyclicAndOnEvent");  // at once on change
  EXPECT_EQ(msgs.at(kStatusId).send_type, "CyclicAndOnEvent");   // at once on a fault change
  for (canid_t id : {kWheelCmdId, kHostHeartbeatId, kEncoderId, kBatteryId, kChargerId, kVersionId,
                     kBaseHeartbeatId}) {
    EXPECT_EQ(msgs.at(id).send_type, "Cyclic") << msgs.at(id).name;
  }
}

// What BaseClient and BaseEmulator actually put on the bus, frame by frame over 10 s, is the
// DBC's cycle time (each stepped every 10 ms, the emulator's fastest period).
TEST_F(Dbc, EachSideSendsEveryFrameAtItsCycleTime) {
  std::int64_t now_us = 0;
  auto clock = [&now_us] { return now_us; };
  auto [client_end, client_peer] = fw::SeqpacketTransport::make_pair(clock);
  auto [base_peer, base_end] = fw::SeqpacketTransport::make_pair(clock);
  fw::BaseClient client(*client_end);
  fw::BaseEmulator base(*base_end);
  std::map<canid_t, int> sent;
  constexpr double kDuration_s = 10.0;
  for (int i = 1; i <= 1000; ++i) {
    now_us = i * 10'000;
    client.step(static_cast<double>(now_us) * 1e-6);
    base.step(static_cast<double>(now_us) * 1e-6);
    fw::RxFrame rx;
    while (client_peer->receive(rx, 0) == fw::RecvResult::frame) ++sent[rx.frame.can_id];
    while (base_peer->receive(rx, 0) == fw::RecvResult::frame) ++sent[rx.frame.can_id];
  }
  for (const auto& [id, m] : msgs) {
    const int expected = m.cycle_ms > 0 ? static_cast<int>(std::lround(kDuration_s * 1000 / m.cycle_ms)) : 0;
    EXPECT_NEAR(sent[id], expected, 1) << m.name << " at " << m.cycle_ms << " ms";
  }
  for (const auto& [id, n] : sent) EXPECT_TRUE(msgs.count(id)) << "0x" << std::hex << id << " is not in the DBC";
}

// The executor steps BaseClient once per control cycle (20 Hz, exec_dt 50 ms): stepped only
// that often, the host still sends each of its frames at the DBC's cycle time.
TEST_F(Dbc, TheHostAtTheExecutorsLoopRateSendsAtItsCycleTimes) {
  std::int64_t now_us = 0;
  auto [client_end, client_peer] = fw::SeqpacketTransport::make_pair([&now_us] { return now_us; });
  fw::BaseClient client(*client_end);
  std::map<canid_t, int> sent;
  for (int i = 1; i <= 200; ++i) {  // 10 s
    now_us = i * 50'000;
    client.step(static_cast<double>(now_us) * 1e-6);
    fw::RxFrame rx;
    while (client_peer->receive(rx, 0) == fw::RecvResult::frame) ++sent[rx.frame.can_id];
  }
  for (canid_t id : {kWheelCmdId, kToolCmdId, kHostHeartbeatId}) {
    EXPECT_NEAR(sent[id], 10'000 / msgs.at(id).cycle_ms, 1) << msgs.at(id).name;
  }
  EXPECT_EQ(sent[kRearmCmdId], 0);
}

// The event frames (send type OnEvent or CyclicAndOnEvent) leave at once, outside the cycle:
// a fault latching, a reset refused and a latch cleared each send a FaultFb with the event and
// its code, and StatusFb goes out with the change.
TEST_F(Dbc, EventFramesGoOutAtOnce) {
  std::int64_t now_us = 10'000;
  auto [base_peer, base_end] = fw::SeqpacketTransport::make_pair([&now_us] { return now_us; });
  fw::BaseEmulator base(*base_end);
  base.step(0.01);
  fw::RxFrame rx;
  while (base_peer->receive(rx, 0) == fw::RecvResult::frame) {}
  auto events = [&] {
    std::vector<std::string> out;
    while (base_peer->receive(rx, 0) == fw::RecvResult::frame) {
      EXPECT_TRUE(msgs.count(rx.frame.can_id));
      if (rx.frame.can_id == kStatusId) out.push_back("status");
      if (rx.frame.can_id != kFaultId) continue;
      FaultFb m;
      std::uint8_t c = 0;
      EXPECT_EQ(unpack(rx.frame, m, c), DecodeError::ok);
      EXPECT_EQ(sig(rx.frame, "FaultEvent"), static_cast<int>(m.event));
      EXPECT_EQ(sig(rx.frame, "FaultCode"), static_cast<int>(m.code));
      EXPECT_NEAR(sig(rx.frame, "BaseTime"), 0.01, 1e-9);  // the base clock at the event
      out.push_back("fault " + std::to_string(static_cast<int>(m.event)) + " " +
                    std::to_string(static_cast<int>(m.code)) + " " + std::to_string(m.latched_bits));
    }
    return out;
  };
  base.set_estop(true);
  EXPECT_EQ(events(), (std::vector<std::string>{"status", "fault 0 2 8"}));  // latched: estop
  base.set_reset_input(true);
  EXPECT_EQ(events(), (std::vector<std::string>{"fault 3 2 8"}));  // refused: estop present
  base.set_reset_input(false);
  base.set_estop(false);
  EXPECT_TRUE(events().empty()) << "releasing the e-stop sent an event";
  base.set_reset_input(true);
  EXPECT_EQ(events(), (std::vector<std::string>{"status", "fault 1 0 0"}));  // cleared by button
}

TEST_F(Dbc, SignalsMatchCodecBytes) {
  can_frame f = pack(WheelCmd{-1500, 820}, 11);
  expect_e2e(f, 11);
  EXPECT_EQ(sig(f, "LeftSpeed"), -1500);
  EXPECT_EQ(sig(f, "RightSpeed"), 820);

  f = pack(ToolCmd{true}, 2);
  expect_e2e(f, 2);
  EXPECT_EQ(sig(f, "ToolOn"), 1);
  f = pack(RearmCmd{}, 3);
  EXPECT_EQ(sig(f, "RearmMagic"), kRearmMagic);
  f = pack(HostHeartbeat{HostState::stopping}, 4);
  EXPECT_EQ(sig(f, "HostState"), 2);

  f = pack(EncoderFb{-20000, 31000, 54321}, 14);
  expect_e2e(f, 14);
  EXPECT_EQ(sig(f, "LeftTicks"), -20000);
  EXPECT_EQ(sig(f, "RightTicks"), 31000);
  EXPECT_NEAR(sig(f, "BaseTime"), 54.321, 1e-9);

  f = pack(BatteryFb{26.125, -4.5, 0.675}, 0);
  expect_e2e(f, 0);
  EXPECT_NEAR(sig(f, "Voltage"), 26.125, 1e-9);
  EXPECT_NEAR(sig(f, "Current"), -4.5, 1e-9);
  EXPECT_NEAR(sig(f, "SoC"), 67.5, 1e-9);

  f = pack(ChargerFb{true, ChargeState::charging}, 5);
  EXPECT_EQ(sig(f, "ChargerContact"), 1);
  EXPECT_EQ(sig(f, "ChargeState"), 1);

  f = pack(StatusFb{kFaultCounterErrors | kFaultEstop, true, true, false, 513, 7}, 6);
  expect_e2e(f, 6);
  EXPECT_EQ(sig(f, "FaultWatchdog"), 0);
  EXPECT_EQ(sig(f, "FaultCounterErrors"), 1);
  EXPECT_EQ(sig(f, "FaultEstop"), 1);
  EXPECT_EQ(sig(f, "Faulted"), 1);
  EXPECT_EQ(sig(f, "ToolOn"), 1);
  EXPECT_EQ(sig(f, "EstopInput"), 0);
  EXPECT_EQ(sig(f, "CrcErrorCount"), 513);
  EXPECT_EQ(sig(f, "CounterErrorCount"), 7);
  EXPECT_EQ(sig(f, "FaultLiftTilt"), 0);
  EXPECT_EQ(sig(f, "FaultBumper"), 0);
  f = pack(StatusFb{kFaultLiftTilt | kFaultBumper, true, false, false, 0, 0}, 8);
  EXPECT_EQ(sig(f, "FaultLiftTilt"), 1);
  EXPECT_EQ(sig(f, "FaultBumper"), 1);
  EXPECT_EQ(sig(f, "FaultMotor"), 0);
  EXPECT_EQ(sig(f, "FaultWatchdog"), 0);

  f = pack(BaseHeartbeat{BaseState::armed}, 7);
  EXPECT_EQ(sig(f, "BaseState"), 1);

  f = pack(VersionFb{1, 2, 3, 1, 1}, 9);
  expect_e2e(f, 9);
  EXPECT_EQ(sig(f, "FwMajor"), 1);
  EXPECT_EQ(sig(f, "FwMinor"), 2);
  EXPECT_EQ(sig(f, "FwPatch"), 3);
  EXPECT_EQ(sig(f, "ProtocolMajor"), 1);
  EXPECT_EQ(sig(f, "ProtocolMinor"), 1);

  f = pack(FaultFb{FaultEvent::reset_refused, FaultCode::tilt, kFaultLiftTilt | kFaultWatchdog, 40000}, 10);
  expect_e2e(f, 10);
  EXPECT_EQ(sig(f, "FaultEvent"), 3);
  EXPECT_EQ(sig(f, "FaultCode"), 5);
  EXPECT_EQ(sig(f, "LatchedFaults"), kFaultLiftTilt | kFaultWatchdog);
  EXPECT_NEAR(sig(f, "BaseTime"), 40.0, 1e-9);
}

TEST(DbcIndependentTool, CanmatrixLoadsIt) {
  // scripts/install-deps installs it: without it the DBC would be checked by our own parser
  // only, so its absence fails.
  ASSERT_EQ(std::system("/usr/bin/python3 -c 'import canmatrix.formats' 2>/dev/null"), 0)
      << "python3-canmatrix not installed (scripts/install-deps installs it)";
  const std::string dbc = std::string(SWATH_SOURCE_DIR) + "/firmware_bridge/swath_base.dbc";
  const can_frame enc = pack(EncoderFb{-20000, 31000, 54321}, 14);
  const can_frame status = pack(StatusFb{kFaultLiftTilt | kFaultBumper, true, false, false, 0, 0}, 3);
  char hex[17] = {}, status_hex[17] = {};
  for (int i = 0; i < 8; ++i) std::snprintf(hex + 2 * i, 3, "%02x", enc.data[i]);
  for (int i = 0; i < 8; ++i) std::snprintf(status_hex + 2 * i, 3, "%02x", status.data[i]);
  const std::string cmd =
      "/usr/bin/python3 -c \"\n"
      "import canmatrix, canmatrix.formats\n"
      "db = canmatrix.formats.loadp_flat('" + dbc + "')\n"
      "f = db.frame_by_id(canmatrix.ArbitrationId(0x180))\n"
      "d = f.decode(bytes.fromhex('" + std::string(hex) + "'))\n"
      "print(len(db.frames), f.name, f.size, f.attributes.get('GenMsgCycleTime'),\n"
      "      int(d['LeftTicks'].phys_value), int(d['RightTicks'].phys_value),\n"
      "      float(d['BaseTime'].phys_value), int(d['Counter'].raw_value),\n"
      "      db.frame_by_id(canmatrix.ArbitrationId(0x182)).signal_by_name('ChargeState').values.get(2))\n"
      "print(' '.join('%s:%s:%s' % (g.name, g.attribute('GenMsgCycleTime', db), g.attribute('GenMsgSendType', db))\n"
      "               for g in sorted(db.frames, key=lambda g: g.arbitration_id.id)))\n"
      "s = db.frame_by_id(canmatrix.ArbitrationId(0x183)).decode(bytes.fromhex('" + std::string(status_hex) + "'))\n"
      "print(' '.join('%s=%d' % (k, int(s[k].raw_value)) for k in ('FaultMotor', 'FaultLiftTilt', 'FaultBumper', 'Faulted')))\n"
      "\" 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512] = {};
  const std::size_t n = fread(buf, 1, sizeof buf - 1, p);
  pclose(p);
  EXPECT_EQ(std::string(buf, n),
            "11 EncoderFb 8 10 -20000 31000 54.321 14 full\n"
            "WheelCmd:50:Cyclic ToolCmd:100:CyclicAndOnEvent RearmCmd:0:OnEvent HostHeartbeat:100:Cyclic "
            "EncoderFb:10:Cyclic BatteryFb:100:Cyclic ChargerFb:100:Cyclic StatusFb:50:CyclicAndOnEvent "
            "VersionFb:1000:Cyclic FaultFb:0:OnEvent BaseHeartbeat:100:Cyclic\n"
            "FaultMotor=0 FaultLiftTilt=1 FaultBumper=1 Faulted=1\n");
}

}  // namespace
}  // namespace swath::fw::proto
