#include "formats/flash/flash_protocol.hpp"

#include <sodium.h>

#include <cstring>

#include "formats/geo/text.hpp"

namespace swath::flash {
namespace {

constexpr std::uint8_t kMagic0 = 'S';
constexpr std::uint8_t kMagic1 = 'F';

void put_u16(std::vector<std::uint8_t>& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_u64(std::vector<std::uint8_t>& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
std::uint64_t get_le(std::span<const std::uint8_t> b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[at + static_cast<std::size_t>(i)]) << (8 * i);
  return v;
}
void put_text(std::vector<std::uint8_t>& b, const std::string& text) {
  const std::size_t n = std::min(text.size(), kMaxTextBytes);
  b.insert(b.end(), text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n));
}

// Text the other side will print: UTF-8 without control characters; `lines` allows '\n'.
Result<std::string> get_text(std::span<const std::uint8_t> b, std::size_t at, const char* what, bool lines) {
  if (b.size() - at > kMaxTextBytes) {
    return make_error(std::string(what) + ": text of " + std::to_string(b.size() - at) + " bytes, at most " +
                      std::to_string(kMaxTextBytes));
  }
  std::string text(b.begin() + static_cast<std::ptrdiff_t>(at), b.end());
  std::size_t from = 0;
  while (from <= text.size()) {
    std::size_t to = lines ? text.find('\n', from) : std::string::npos;
    if (to == std::string::npos) to = text.size();
    if (auto p = text_problem(std::string_view(text).substr(from, to - from))) {
      return make_error(std::string(what) + ": " + *p + " (of the line at byte " + std::to_string(from) + ")");
    }
    from = to + 1;
  }
  return text;
}

Result<Message> wrong_size(const char* what, std::size_t got, const std::string& expected) {
  return make_error(std::string(what) + " payload of " + std::to_string(got) + " bytes, expected " + expected);
}

Result<Message> decode_offer(std::span<const std::uint8_t> p) {
  if (p.size() != 43) return wrong_size("offer", p.size(), "43");
  Offer o;
  o.version = static_cast<std::uint16_t>(get_le(p, 0, 2));
  if (o.version != kProtocolVersion) {
    return make_error("offer: protocol version " + std::to_string(o.version) + ", this side speaks " +
                      std::to_string(kProtocolVersion));
  }
  if (p[2] & ~1U) return make_error("offer: unknown flags 0x" + hex(p.subspan(2, 1)));
  o.at_dock = (p[2] & 1U) != 0;
  o.size_bytes = get_le(p, 3, 8);
  if (o.size_bytes == 0 || o.size_bytes > kMaxRouteBytes) {
    return make_error("offer: route of " + std::to_string(o.size_bytes) + " bytes, expected 1 to " +
                      std::to_string(kMaxRouteBytes));
  }
  std::memcpy(o.sha256.data(), p.data() + 11, 32);
  return Message{o};
}

Result<Message> decode_chunk(std::span<const std::uint8_t> p) {
  if (p.size() < 9 || p.size() > 8 + kMaxChunkBytes) {
    return wrong_size("chunk", p.size(), "9 to " + std::to_string(8 + kMaxChunkBytes));
  }
  Chunk c;
  c.offset = get_le(p, 0, 8);
  if (c.offset >= kMaxRouteBytes) return make_error("chunk: offset " + std::to_string(c.offset) + " beyond any route");
  c.data.assign(p.begin() + 8, p.end());
  return Message{std::move(c)};
}

Result<Message> decode_result(std::span<const std::uint8_t> p) {
  if (p.size() < 17) return wrong_size("result", p.size(), "at least 17");
  InstallResult r;
  if (p[0] != static_cast<std::uint8_t>(Outcome::installed) && p[0] != static_cast<std::uint8_t>(Outcome::deferred)) {
    return make_error("result: unknown outcome " + std::to_string(p[0]));
  }
  r.outcome = static_cast<Outcome>(p[0]);
  r.route_plan_hash = get_le(p, 1, 8);
  r.active_plan_hash = get_le(p, 9, 8);
  auto text = get_text(p, 17, "result", false);
  if (!text) return make_error(text.error());
  r.text = std::move(*text);
  return Message{std::move(r)};
}

Result<Message> decode_refused(std::span<const std::uint8_t> p) {
  if (p.empty() || p[0] > 1) return make_error("refused: expected a retry byte 0 or 1");
  auto text = get_text(p, 1, "refused", false);
  if (!text) return make_error(text.error());
  return Message{Refused{p[0] == 1, std::move(*text)}};
}

Result<Message> decode_version(std::span<const std::uint8_t> p) {
  if (p.size() != 2) return wrong_size("status request", p.size(), "2");
  const auto v = static_cast<std::uint16_t>(get_le(p, 0, 2));
  if (v != kProtocolVersion) {
    return make_error("status request: protocol version " + std::to_string(v) + ", this side speaks " +
                      std::to_string(kProtocolVersion));
  }
  return Message{StatusRequest{v}};
}

}  // namespace

Sha256 sha256(std::span<const std::uint8_t> bytes) {
  static const bool sodium_ready = sodium_init() >= 0;  // picks the fastest implementation
  (void)sodium_ready;
  Sha256 out{};
  crypto_hash_sha256(out.data(), bytes.data(), bytes.size());
  return out;
}

std::string hex(std::span<const std::uint8_t> bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(bytes.size() * 2);
  for (std::uint8_t b : bytes) {
    s.push_back(digits[b >> 4]);
    s.push_back(digits[b & 15]);
  }
  return s;
}

MessageType message_type(const Message& m) {
  static constexpr MessageType types[] = {MessageType::offer,  MessageType::chunk,  MessageType::commit,
                                          MessageType::status_request, MessageType::resume, MessageType::result,
                                          MessageType::refused, MessageType::status};
  return types[m.index()];
}

const char* to_string(MessageType type) {
  switch (type) {
    case MessageType::offer: return "offer";
    case MessageType::chunk: return "chunk";
    case MessageType::commit: return "commit";
    case MessageType::status_request: return "status request";
    case MessageType::resume: return "resume";
    case MessageType::result: return "result";
    case MessageType::refused: return "refused";
    case MessageType::status: return "status";
  }
  return "unknown";
}

std::vector<std::uint8_t> encode_frame(const Message& m) {
  std::vector<std::uint8_t> p;
  if (const auto* o = std::get_if<Offer>(&m)) {
    put_u16(p, o->version);
    p.push_back(o->at_dock ? 1 : 0);
    put_u64(p, o->size_bytes);
    p.insert(p.end(), o->sha256.begin(), o->sha256.end());
  } else if (const auto* c = std::get_if<Chunk>(&m)) {
    put_u64(p, c->offset);
    p.insert(p.end(), c->data.begin(), c->data.end());
  } else if (const auto* s = std::get_if<StatusRequest>(&m)) {
    put_u16(p, s->version);
  } else if (const auto* r = std::get_if<Resume>(&m)) {
    put_u64(p, r->offset);
  } else if (const auto* i = std::get_if<InstallResult>(&m)) {
    p.push_back(static_cast<std::uint8_t>(i->outcome));
    put_u64(p, i->route_plan_hash);
    put_u64(p, i->active_plan_hash);
    put_text(p, i->text);
  } else if (const auto* f = std::get_if<Refused>(&m)) {
    p.push_back(f->retry ? 1 : 0);
    put_text(p, f->text);
  } else if (const auto* st = std::get_if<Status>(&m)) {
    put_text(p, st->text);
  }
  std::vector<std::uint8_t> frame{kMagic0, kMagic1, static_cast<std::uint8_t>(message_type(m)), 0};
  put_u32(frame, static_cast<std::uint32_t>(p.size()));
  frame.insert(frame.end(), p.begin(), p.end());
  return frame;
}

Result<Message> decode_payload(std::uint8_t type, std::span<const std::uint8_t> payload) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::offer: return decode_offer(payload);
    case MessageType::chunk: return decode_chunk(payload);
    case MessageType::commit:
      if (!payload.empty()) return wrong_size("commit", payload.size(), "0");
      return Message{Commit{}};
    case MessageType::status_request: return decode_version(payload);
    case MessageType::resume: {
      if (payload.size() != 8) return wrong_size("resume", payload.size(), "8");
      return Message{Resume{get_le(payload, 0, 8)}};
    }
    case MessageType::result: return decode_result(payload);
    case MessageType::refused: return decode_refused(payload);
    case MessageType::status: {
      auto text = get_text(payload, 0, "status", true);
      if (!text) return make_error(text.error());
      return Message{Status{std::move(*text)}};
    }
  }
  return make_error("unknown message type 0x" + hex(std::span<const std::uint8_t>(&type, 1)));
}

void FrameReader::feed(std::span<const std::uint8_t> bytes) {
  if (start_ > 0 && start_ == buf_.size()) {
    buf_.clear();
    start_ = 0;
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
}

Result<std::optional<Message>> FrameReader::next() {
  const std::span<const std::uint8_t> avail(buf_.data() + start_, buf_.size() - start_);
  if (avail.size() >= 2 && (avail[0] != kMagic0 || avail[1] != kMagic1)) {
    return make_error("not a swath flash frame (bytes 0x" + hex(avail.first(2)) + " where 'SF' belongs)");
  }
  if (avail.size() < kHeaderBytes) return std::optional<Message>{};
  if (avail[3] != 0) return make_error("frame: reserved byte 0x" + hex(avail.subspan(3, 1)) + ", expected 00");
  const std::uint64_t length = get_le(avail, 4, 4);
  if (length > kMaxPayloadBytes) {
    return make_error("frame: payload of " + std::to_string(length) + " bytes, at most " +
                      std::to_string(kMaxPayloadBytes));
  }
  if (avail.size() < kHeaderBytes + length) return std::optional<Message>{};
  auto m = decode_payload(avail[2], avail.subspan(kHeaderBytes, static_cast<std::size_t>(length)));
  if (!m) return make_error(m.error());
  start_ += kHeaderBytes + static_cast<std::size_t>(length);
  if (start_ > (1U << 16) && start_ * 2 > buf_.size()) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  return std::optional<Message>(std::move(*m));
}

}  // namespace swath::flash
