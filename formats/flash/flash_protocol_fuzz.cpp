// libFuzzer target: the robot's frame decoder must return (a message, "need more", or an error)
// for any byte stream fed in any split, and every message it accepts must re-encode to the
// very frame it came from.
#include <cstdlib>
#include <vector>

#include "formats/flash/flash_protocol.hpp"

namespace {

// Feeds `bytes` in pieces whose sizes come from the first byte, as TCP would cut them.
void check(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;
  const std::size_t piece = 1 + bytes[0] % 61;
  bytes = bytes.subspan(1);
  swath::flash::FrameReader reader;
  std::size_t consumed = 0;
  for (std::size_t at = 0; at < bytes.size(); at += piece) {
    reader.feed(bytes.subspan(at, std::min(piece, bytes.size() - at)));
    for (;;) {
      auto m = reader.next();
      if (!m) {
        if (m.error().empty()) std::abort();
        return;
      }
      if (!*m) break;
      const std::vector<std::uint8_t> again = swath::flash::encode_frame(**m);
      if (consumed + again.size() > bytes.size() ||
          !std::equal(again.begin(), again.end(), bytes.begin() + static_cast<std::ptrdiff_t>(consumed))) {
        std::abort();
      }
      consumed += again.size();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check({data, size});
  return 0;
}
