// libFuzzer target: the route decoder must return (ok or an error) for any bytes, and what
// it accepts must survive encode -> decode -> encode byte-identically.
//
// Random bytes almost never carry valid CRCs, which would stop the fuzzer at the checksum
// check; so each input is decoded twice: as it is, and with its section and file CRCs
// recomputed, which lets mutations reach the section parsers.
#include <cstdlib>
#include <cstring>
#include <vector>

#include "formats/route/crc32c.hpp"
#include "formats/route/route_codec.hpp"

namespace {

std::uint32_t get_u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);  // the fuzz host is little-endian, like the format
  return v;
}
void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  std::memcpy(b.data() + at, &v, 4);
}

void fix_checksums(std::vector<std::uint8_t>& b) {
  if (b.size() < 32) return;
  const std::uint64_t body = get_u32(b, 24);
  if (body < 36 || body > b.size()) return;
  const std::uint64_t n = get_u32(b, 20);
  for (std::uint64_t i = 0; i < n && 32 + 16 * (i + 1) <= body - 4; ++i) {
    const std::size_t at = 32 + 16 * i;
    const std::uint64_t off = get_u32(b, at + 4), len = get_u32(b, at + 8);
    if (off + len <= body - 4) put_u32(b, at + 12, swath::crc32c({b.data() + off, len}));
  }
  put_u32(b, body - 4, swath::crc32c({b.data(), body - 4}));
}

void check(std::span<const std::uint8_t> bytes) {
  swath::DecodeOptions options;
  options.max_waypoints = 200'000;
  auto d = swath::decode_route(bytes, options);
  if (!d.ok()) {
    if (d.error().empty()) std::abort();
    return;
  }
  auto again = swath::encode_route(d->route);
  if (!again.ok()) std::abort();
  auto second = swath::decode_route(*again, options);
  if (!second.ok()) std::abort();
  auto third = swath::encode_route(second->route);
  if (!third.ok() || *third != *again) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check({data, size});
  std::vector<std::uint8_t> fixed(data, data + size);
  fix_checksums(fixed);
  check(fixed);
  return 0;
}
