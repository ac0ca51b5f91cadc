// The reader must reject any byte string without crashing.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "formats/mcap/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto r = swath::mcap::parse(std::string_view(reinterpret_cast<const char*>(data), size));
  (void)r.ok();
  return 0;
}
