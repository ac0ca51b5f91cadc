#include "formats/geo/text.hpp"

#include <cstdint>
#include <cstdio>

namespace swath {
namespace {

std::string invalid_at(std::size_t at) { return "invalid UTF-8 at byte " + std::to_string(at); }

// The length of the UTF-8 sequence a lead byte starts and the bits it contributes; 0 for a
// byte that cannot start one (a continuation byte, 0xC0, 0xC1, 0xF5-0xFF).
int sequence_length(std::uint8_t lead, std::uint32_t& bits) {
  if (lead < 0x80) { bits = lead; return 1; }
  if (lead >= 0xC2 && lead <= 0xDF) { bits = lead & 0x1FU; return 2; }
  if (lead >= 0xE0 && lead <= 0xEF) { bits = lead & 0x0FU; return 3; }
  if (lead >= 0xF0 && lead <= 0xF4) { bits = lead & 0x07U; return 4; }
  return 0;
}

}  // namespace

std::optional<std::string> text_problem(std::string_view text) {
  static constexpr std::uint32_t kMinForLength[] = {0, 0, 0x80, 0x800, 0x10000};
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t at = i;
    std::uint32_t cp = 0;
    const int n = sequence_length(static_cast<std::uint8_t>(text[i]), cp);
    if (n == 0 || text.size() - i < static_cast<std::size_t>(n)) return invalid_at(at);
    for (int k = 1; k < n; ++k) {
      const auto c = static_cast<std::uint8_t>(text[i + k]);
      if ((c & 0xC0U) != 0x80U) return invalid_at(at);
      cp = (cp << 6) | (c & 0x3FU);
    }
    if (cp < kMinForLength[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      return invalid_at(at);
    }
    if (cp < 0x20 || (cp >= 0x7F && cp <= 0x9F)) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "%04X", static_cast<unsigned>(cp));
      return std::string("control character U+") + hex + " at byte " + std::to_string(at);
    }
    i += static_cast<std::size_t>(n);
  }
  return std::nullopt;
}

std::string escaped_text(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<std::uint8_t>(ch);
    if (c >= 0x20 && c < 0x7F && c != '\\') {
      out.push_back(ch);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned>(c));
      out += hex;
    }
  }
  return out;
}

}  // namespace swath
