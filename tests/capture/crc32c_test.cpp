#include "capture/crc32c.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace hullcap::capture {
namespace {

TEST(Crc32c, KnownVectors) {
  // RFC 3720 (iSCSI) check value and test patterns.
  const std::string check = "123456789";
  EXPECT_EQ(Crc32c(check.data(), check.size()), 0xE3069283u);
  EXPECT_EQ(Crc32cPortable(check.data(), check.size()), 0xE3069283u);
  std::vector<std::uint8_t> zeros(32, 0), ones(32, 0xFF), inc(32);
  for (int i = 0; i < 32; ++i) inc[std::size_t(i)] = std::uint8_t(i);
  EXPECT_EQ(Crc32c(zeros.data(), 32), 0x8A9136AAu);
  EXPECT_EQ(Crc32c(ones.data(), 32), 0x62A8AB43u);
  EXPECT_EQ(Crc32c(inc.data(), 32), 0x46DD794Eu);
  EXPECT_EQ(Crc32c(nullptr, 0), 0u);
}

TEST(Crc32c, FastPathAgreesWithTableAtEveryLengthAndAlignment) {
  std::mt19937 rng(3);
  std::vector<std::uint8_t> buf(5000);
  for (auto& b : buf) b = std::uint8_t(rng());
  for (std::size_t off = 0; off < 9; ++off)
    for (std::size_t len : {0, 1, 7, 8, 9, 63, 64, 65, 1000, 4991})
      ASSERT_EQ(Crc32c(buf.data() + off, len), Crc32cPortable(buf.data() + off, len)) << off << " " << len;
}

TEST(Crc32c, ContinuesAcrossPieces) {
  std::mt19937 rng(4);
  std::vector<std::uint8_t> buf(3000);
  for (auto& b : buf) b = std::uint8_t(rng());
  const std::uint32_t whole = Crc32c(buf.data(), buf.size());
  for (std::size_t cut : {1, 100, 1499, 2999}) {
    const std::uint32_t a = Crc32c(buf.data(), cut);
    EXPECT_EQ(Crc32c(buf.data() + cut, buf.size() - cut, a), whole);
    EXPECT_EQ(Crc32cPortable(buf.data() + cut, buf.size() - cut, Crc32cPortable(buf.data(), cut)), whole);
  }
  buf[1234] ^= 0x10;  // a single flipped bit is always detected
  EXPECT_NE(Crc32c(buf.data(), buf.size()), whole);
}

}  // namespace
}  // namespace hullcap::capture
