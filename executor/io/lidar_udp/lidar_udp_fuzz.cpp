// libFuzzer: the LiDAR datagram decoder and assembler on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "executor/io/lidar_udp/lidar_udp.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static swath::io::LidarAssembler assembler({0.3, 0.0, 0.45, 0.5}, 4096);
  assembler.feed(std::span<const std::uint8_t>(data, size));
  return 0;
}
