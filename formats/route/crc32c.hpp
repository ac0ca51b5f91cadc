// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), the checksum of every `.swr` section
// and of the whole file. Chosen over CRC-32 for its better error detection on short blocks.
#pragma once

#include <cstdint>
#include <span>

namespace swath {

// `crc` continues a previous call; start with 0. crc32c("123456789") == 0xE3069283.
std::uint32_t crc32c(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

}  // namespace swath
