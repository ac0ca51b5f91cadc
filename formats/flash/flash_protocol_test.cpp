// The flashing protocol's frames: every message round-trips, however TCP splits the stream,
// and every malformed frame is refused with a message saying what is wrong.
#include "formats/flash/flash_protocol.hpp"

#include <gtest/gtest.h>

#include "formats/flash/flash_link.hpp"

namespace swath::flash {
namespace {

std::vector<Message> every_message() {
  Offer offer;
  offer.at_dock = true;
  offer.size_bytes = 123456;
  offer.sha256 = sha256(std::vector<std::uint8_t>{1, 2, 3});
  return {offer,
          Chunk{4096, std::vector<std::uint8_t>(kMaxChunkBytes, 0xA5)},
          Commit{},
          StatusRequest{},
          Resume{77},
          InstallResult{Outcome::deferred, 0x0123456789abcdefULL, 42, "deferred: a mission is running"},
          Refused{true, "upload damaged"},
          Status{"active: slot a\nslot a: plan hash 0000000000000001\n"}};
}

std::vector<std::uint8_t> stream_of(const std::vector<Message>& ms) {
  std::vector<std::uint8_t> s;
  for (const Message& m : ms) {
    const auto f = encode_frame(m);
    s.insert(s.end(), f.begin(), f.end());
  }
  return s;
}

std::string first_error(std::vector<std::uint8_t> bytes) {
  FrameReader r;
  r.feed(bytes);
  for (;;) {
    auto m = r.next();
    if (!m) return m.error();
    if (!*m) return "(incomplete)";
  }
}

TEST(FlashProtocol, Sha256IsTheStandardOne) {
  const std::string abc = "abc";
  EXPECT_EQ(hex(sha256({reinterpret_cast<const std::uint8_t*>(abc.data()), abc.size()})),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(FlashProtocol, EveryMessageRoundTripsInAnySplit) {
  const auto messages = every_message();
  const auto stream = stream_of(messages);
  for (std::size_t piece : {std::size_t{1}, std::size_t{7}, std::size_t{4096}, stream.size()}) {
    FrameReader r;
    std::vector<Message> got;
    for (std::size_t at = 0; at < stream.size(); at += piece) {
      r.feed({stream.data() + at, std::min(piece, stream.size() - at)});
      for (;;) {
        auto m = r.next();
        ASSERT_TRUE(m) << m.error();
        if (!*m) break;
        got.push_back(std::move(**m));
      }
    }
    ASSERT_EQ(got.size(), messages.size()) << "piece " << piece;
    EXPECT_EQ(stream_of(got), stream) << "piece " << piece;
    EXPECT_EQ(std::get<Offer>(got[0]).size_bytes, 123456U);
    EXPECT_TRUE(std::get<Offer>(got[0]).at_dock);
    EXPECT_EQ(std::get<Chunk>(got[1]).offset, 4096U);
    EXPECT_EQ(std::get<InstallResult>(got[5]).route_plan_hash, 0x0123456789abcdefULL);
    EXPECT_EQ(std::get<Refused>(got[6]).text, "upload damaged");
    EXPECT_EQ(r.buffered(), 0U);
  }
}

TEST(FlashProtocol, MalformedFramesAreRefusedWithTheReason) {
  const auto offer = encode_frame(Offer{kProtocolVersion, false, 10, {}});
  auto http = std::vector<std::uint8_t>{'G', 'E', 'T', ' ', '/', ' ', 'H', 'T', 'T', 'P'};
  EXPECT_NE(first_error(http).find("not a swath flash frame"), std::string::npos);

  auto reserved = offer;
  reserved[3] = 1;
  EXPECT_NE(first_error(reserved).find("reserved byte 0x01"), std::string::npos);

  auto huge = offer;
  huge[7] = 0x7f;  // a length of ~2 GB is refused from the header, before any buffering
  EXPECT_NE(first_error(huge).find("at most " + std::to_string(kMaxPayloadBytes)), std::string::npos);

  auto version = offer;
  version[8] = 9;
  EXPECT_NE(first_error(version).find("protocol version 9"), std::string::npos);

  auto flags = offer;
  flags[10] = 0x80;
  EXPECT_NE(first_error(flags).find("unknown flags 0x80"), std::string::npos);

  EXPECT_NE(first_error(encode_frame(Offer{kProtocolVersion, false, 0, {}})).find("route of 0 bytes"),
            std::string::npos);
  EXPECT_NE(first_error(encode_frame(Offer{kProtocolVersion, false, kMaxRouteBytes + 1, {}})).find("expected 1 to"),
            std::string::npos);

  auto unknown = encode_frame(Commit{});
  unknown[2] = 0x42;
  EXPECT_NE(first_error(unknown).find("unknown message type 0x42"), std::string::npos);

  EXPECT_NE(first_error(encode_frame(Chunk{0, {}})).find("chunk payload of 8 bytes"), std::string::npos);

  auto bell = encode_frame(Refused{false, "ring\a"});
  EXPECT_NE(first_error(bell).find("control character U+0007"), std::string::npos);
  auto newline = encode_frame(Refused{false, "two\nlines"});
  EXPECT_NE(first_error(newline).find("control character U+000A"), std::string::npos);

  auto truncated = offer;
  truncated.resize(truncated.size() - 1);
  EXPECT_EQ(first_error(truncated), "(incomplete)");
}

TEST(FlashProtocol, EndpointsParseAndNameTheirMistake) {
  auto e = parse_endpoint("robot-7.local");
  ASSERT_TRUE(e) << e.error();
  EXPECT_EQ(e->host, "robot-7.local");
  EXPECT_EQ(e->port, kDefaultPort);
  e = parse_endpoint("10.0.0.7:9000");
  ASSERT_TRUE(e) << e.error();
  EXPECT_EQ(e->port, 9000);
  e = parse_endpoint("[::1]:9001");
  ASSERT_TRUE(e) << e.error();
  EXPECT_EQ(e->host, "::1");
  EXPECT_EQ(to_string(*e), "[::1]:9001");
  EXPECT_NE(parse_endpoint("robot:http").error().find("port 'http' is not a number"), std::string::npos);
  EXPECT_NE(parse_endpoint("robot:70000").error().find("port '70000'"), std::string::npos);
  EXPECT_NE(parse_endpoint(":9000").error().find("no host"), std::string::npos);
  EXPECT_NE(parse_endpoint("::1").error().find("[ADDRESS]:PORT"), std::string::npos);
}

}  // namespace
}  // namespace swath::flash
