// libFuzzer target: the route decoder must return (ok or an error) for any bytes, and what
// it accepts must survive encode -> decode -> encode byte-identically.
#include <cstdlib>

#include "formats/route/route_codec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  swath::DecodeOptions options;
  options.max_waypoints = 200'000;
  auto d = swath::decode_route({data, size}, options);
  if (d.ok()) {
    auto again = swath::encode_route(d->route);
    if (!again.ok()) std::abort();
    auto second = swath::decode_route(*again, options);
    if (!second.ok()) std::abort();
    auto third = swath::encode_route(second->route);
    if (!third.ok() || *third != *again) std::abort();
  }
  return 0;
}
