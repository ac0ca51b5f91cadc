// The route-flashing protocol between `swath flash` (office) and `swath-exec receive` (robot):
// framed messages over one TCP connection. Byte layout in formats/flash/README.md.
//
//   frame   = 'S' 'F' type(u8) reserved(u8, 0) length(u32 LE) payload[length]
//   client  offer, chunk, commit, status_request
//   robot   resume (the offset to send from), result, refused, status
//
// Decoding never throws and never trusts a length field beyond kMaxPayloadBytes: every malformed
// input becomes an Error naming what is wrong.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "formats/geo/result.hpp"

namespace swath::flash {

inline constexpr std::uint16_t kProtocolVersion = 1;
inline constexpr std::uint16_t kDefaultPort = 7420;
inline constexpr std::size_t kHeaderBytes = 8;
inline constexpr std::size_t kMaxChunkBytes = 16 * 1024;
inline constexpr std::size_t kMaxTextBytes = 16 * 1024;
inline constexpr std::size_t kMaxPayloadBytes = kMaxChunkBytes + 8;
// Larger than any route the planner writes for a site (a few hundred KB); bounds the staging file.
inline constexpr std::uint64_t kMaxRouteBytes = 64ULL << 20;

using Sha256 = std::array<std::uint8_t, 32>;
Sha256 sha256(std::span<const std::uint8_t> bytes);
std::string hex(std::span<const std::uint8_t> bytes);  // lowercase

enum class MessageType : std::uint8_t {
  offer = 0x01,
  chunk = 0x02,
  commit = 0x03,
  status_request = 0x04,
  resume = 0x81,
  result = 0x82,
  refused = 0x83,
  status = 0x84,
};

// "I have a route of `size_bytes` whose SHA-256 is `sha256`"; `at_dock`: if a mission is
// running, keep it to apply at the next dock instead of refusing.
struct Offer {
  std::uint16_t version = kProtocolVersion;
  bool at_dock = false;
  std::uint64_t size_bytes = 0;
  Sha256 sha256{};
};
// Bytes [offset, offset + data.size()) of the offered route; 1..kMaxChunkBytes of them.
struct Chunk {
  std::uint64_t offset = 0;
  std::vector<std::uint8_t> data;
};
// All bytes sent: verify and install (or defer).
struct Commit {};
struct StatusRequest {
  std::uint16_t version = kProtocolVersion;
};
// The robot already holds the first `offset` bytes of the offered route: send from there.
struct Resume {
  std::uint64_t offset = 0;
};
enum class Outcome : std::uint8_t { installed = 1, deferred = 2 };
// installed: `route_plan_hash` is now active (== active_plan_hash). deferred: the route waits
// for the next dock, `active_plan_hash` is the route the running mission drives.
struct InstallResult {
  Outcome outcome = Outcome::installed;
  std::uint64_t route_plan_hash = 0;
  std::uint64_t active_plan_hash = 0;
  std::string text;  // one line
};
// The robot will not take this route (or this request); `retry`: a fresh attempt may succeed
// (the staged upload was damaged), otherwise it is final.
struct Refused {
  bool retry = false;
  std::string text;  // one line
};
struct Status {
  std::string text;  // lines
};

using Message = std::variant<Offer, Chunk, Commit, StatusRequest, Resume, InstallResult, Refused, Status>;

MessageType message_type(const Message& m);
const char* to_string(MessageType type);
// The whole frame, header included. Texts longer than kMaxTextBytes are cut there.
std::vector<std::uint8_t> encode_frame(const Message& m);
// One payload of a known type (the part after the header).
Result<Message> decode_payload(std::uint8_t type, std::span<const std::uint8_t> payload);

// Splits a byte stream into messages. After an error the stream cannot be resynchronised: the
// caller answers (if it can) and closes the connection.
class FrameReader {
 public:
  void feed(std::span<const std::uint8_t> bytes);
  // A message, nothing yet (a frame not complete), or what is wrong with the next frame.
  Result<std::optional<Message>> next();
  std::size_t buffered() const { return buf_.size() - start_; }

 private:
  std::vector<std::uint8_t> buf_;
  std::size_t start_ = 0;
};

}  // namespace swath::flash
