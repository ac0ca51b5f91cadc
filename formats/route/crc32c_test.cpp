#include "formats/route/crc32c.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <vector>

namespace swath {
namespace {

// RFC 3720, Appendix B.4 test vectors.
TEST(Crc32c, Rfc3720Vectors) {
  std::vector<std::uint8_t> b(32, 0x00);
  EXPECT_EQ(crc32c(b), 0x8a9136aaU);
  std::fill(b.begin(), b.end(), 0xff);
  EXPECT_EQ(crc32c(b), 0x62a8ab43U);
  std::iota(b.begin(), b.end(), 0);
  EXPECT_EQ(crc32c(b), 0x46dd794eU);
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(31 - i);
  EXPECT_EQ(crc32c(b), 0x113fdb5cU);
}

TEST(Crc32c, CheckValueAndIncremental) {
  const std::string s = "123456789";
  const std::span<const std::uint8_t> all(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  EXPECT_EQ(crc32c(all), 0xe3069283U);
  EXPECT_EQ(crc32c(all.subspan(4), crc32c(all.first(4))), 0xe3069283U);
}

}  // namespace
}  // namespace swath
