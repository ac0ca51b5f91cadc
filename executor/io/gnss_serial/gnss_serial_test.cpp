// The adapter against a real pseudo-terminal: bytes written into the master arrive unchanged
// through the slave opened in raw mode, and the survey log read that way parses completely.
#include "executor/io/gnss_serial/gnss_serial.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "formats/gnss/gnss_parser.hpp"

namespace swath::io {
namespace {

struct Pty {
  int master = -1, slave = -1;
  std::string name;
  Pty() {
    char buf[256];
    if (::openpty(&master, &slave, buf, nullptr, nullptr) == 0) name = buf;
    // Non-blocking master: the test writes as fast as the pty takes it and checks for echo.
    if (master >= 0) ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
  }
};

struct Counter : gnss::GnssSink {
  int gga = 0, rmc = 0, gst = 0, uni = 0;
  void on_gga(const gnss::Gga&) override { ++gga; }
  void on_rmc(const gnss::Rmc&) override { ++rmc; }
  void on_gst(const gnss::Gst&) override { ++gst; }
  void on_uniheading(const gnss::UniHeading&) override { ++uni; }
};

std::vector<std::uint8_t> read_until(GnssSerial& port, std::size_t n) {
  std::vector<std::uint8_t> got;
  std::uint8_t buf[4096];
  for (int idle = 0; got.size() < n && idle < 50;) {
    const auto s = port.read_some(buf, 20);
    if (s.empty()) {
      ++idle;
    } else {
      idle = 0;
    }
    got.insert(got.end(), s.begin(), s.end());
  }
  return got;
}

TEST(GnssSerial, RawBytesArriveUnchanged) {
  Pty pty;
  ASSERT_FALSE(pty.name.empty());
  auto port = GnssSerial::open(pty.name, 115200);
  ASSERT_TRUE(port.ok()) << port.error();
  // CR, LF, Ctrl-C, XON/XOFF, DEL, NUL and high bytes: a cooked tty would eat or translate them.
  const std::vector<std::uint8_t> bytes = {'$', '\r', '\n', 0x03, 0x11, 0x13, 0x7f, 0x00,
                                           0xff, 0x80, '\r', 'x', 0x04, 0x1a, '\n'};
  ASSERT_EQ(::write(pty.master, bytes.data(), bytes.size()),
            static_cast<ssize_t>(bytes.size()));
  EXPECT_EQ(read_until(*port, bytes.size()), bytes);
  // No echo back into the master side.
  std::uint8_t echo[16];
  EXPECT_LE(::read(pty.master, echo, sizeof echo), 0);
}

TEST(GnssSerial, SurveyLogThroughPtyParsesCompletely) {
  std::ifstream in(std::string(SWATH_SOURCE_DIR) + "/sites/seq01/perimeter.nmea", std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string log = ss.str().substr(0, 60000);  // a pty buffer's worth, in pieces
  Pty pty;
  auto port = GnssSerial::open(pty.name, 460800);
  ASSERT_TRUE(port.ok()) << port.error();
  gnss::GnssParser parser;
  Counter sink;
  std::uint8_t buf[512];
  std::size_t sent = 0, received = 0;
  while (received < log.size()) {
    if (sent < log.size()) {
      const std::size_t n = std::min<std::size_t>(777, log.size() - sent);
      const ssize_t w = ::write(pty.master, log.data() + sent, n);
      if (w > 0) sent += static_cast<std::size_t>(w);
    }
    const auto s = port->read_some(buf, 20);
    if (s.empty() && sent == log.size() && port->read_some(buf, 200).empty()) break;
    parser.feed(s, sink);
    received += s.size();
  }
  EXPECT_EQ(received, log.size());
  std::size_t lines = 0;
  for (const char c : log) lines += c == '\n';
  EXPECT_EQ(static_cast<std::size_t>(sink.gga + sink.rmc + sink.gst + sink.uni), lines);
  EXPECT_EQ(parser.stats().bad_checksum, 0u);
  EXPECT_GT(sink.uni, 0);
}

TEST(GnssSerial, ErrorsNameTheProblem) {
  const auto missing = GnssSerial::open("/nonexistent/ttyGNSS", 115200);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("/nonexistent/ttyGNSS"), std::string::npos);
  Pty pty;
  const auto bad_baud = GnssSerial::open(pty.name, 12345);
  ASSERT_FALSE(bad_baud.ok());
  EXPECT_NE(bad_baud.error().find("12345"), std::string::npos);
  const auto not_tty = GnssSerial::open("/dev/null", 115200);
  EXPECT_FALSE(not_tty.ok());
}

TEST(GnssSerial, ClosedMasterIsReportedNotFatal) {
  Pty pty;
  auto port = GnssSerial::open(pty.name, 115200);
  ASSERT_TRUE(port.ok()) << port.error();
  ::close(pty.master);
  pty.master = -1;
  ::close(pty.slave);  // our own handle; the adapter keeps its descriptor
  pty.slave = -1;
  std::uint8_t buf[64];
  EXPECT_TRUE(port->read_some(buf, 50).empty());
  EXPECT_TRUE(port->failed());
  EXPECT_FALSE(port->last_error().empty());
}

}  // namespace
}  // namespace swath::io
