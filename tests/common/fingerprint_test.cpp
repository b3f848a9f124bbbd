#include "common/fingerprint.h"

#include "common/atomic_file.h"
#include "tests/distributed/test_dirs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <set>
#include <thread>

namespace hullcap {
namespace {

using distributed::testing::ScratchDir;

std::string RandomBytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = char(rng() & 0xFF);
  return s;
}

TEST(HashBytesTest, EveryFlippedBitChangesTheHash) {
  const std::string data = RandomBytes(1000, 1);
  const std::uint64_t h0 = HashBytes(data.data(), data.size());
  std::set<std::uint64_t> seen{h0};
  for (std::size_t i = 0; i < data.size(); i += 7) {
    std::string d = data;
    d[i] ^= char(1 << (i % 8));
    seen.insert(HashBytes(d.data(), d.size()));
  }
  EXPECT_EQ(seen.size(), 1 + (data.size() + 6) / 7);  // no collisions among 144 near-identical inputs
  EXPECT_NE(HashBytes(data.data(), data.size(), 1), h0);  // the seed matters
  // Trailing zero bytes are content, not padding.
  const std::string a("ab"), b("ab\0", 3);
  EXPECT_NE(HashBytes(a.data(), a.size()), HashBytes(b.data(), b.size()));
}

TEST(HashBytesTest, FileDigestStreamsTheSameHashAcrossBufferBoundaries) {
  ScratchDir dir("fp_stream");
  for (std::size_t n : {0, 1, 7, 8, 9, 65535, 65536, 65537, 200003}) {
    const std::string data = RandomBytes(n, unsigned(n));
    WriteFileAtomically(dir / "f.bin", data);
    const FileDigest d = DigestFile(dir / "f.bin");
    ASSERT_TRUE(d.exists);
    EXPECT_EQ(d.size, n);
    EXPECT_EQ(d.hash, HashBytes(data.data(), data.size())) << n << " bytes";
  }
  EXPECT_FALSE(DigestFile(dir / "none.bin").exists);
}

TEST(FingerprintTest, ChangesWhenAnInputFileChangesAppearsOrAnOptionDiffers) {
  ScratchDir dir("fp_inputs");
  const std::string in = dir / "input.png";
  auto digest = [&](const std::string& option) {
    return Fingerprint(dir.path()).Add("rounds", option).AddFile(in).Digest();
  };
  const std::string absent = digest("3");
  WriteFileAtomically(in, std::string("first"));
  const std::string present = digest("3");
  EXPECT_NE(absent, present);
  EXPECT_EQ(present, digest("3"));  // deterministic
  EXPECT_NE(present, digest("4"));
  // Same size, later modification time.
  std::filesystem::last_write_time(in, std::filesystem::last_write_time(in) + std::chrono::seconds(2));
  EXPECT_NE(present, digest("3"));
  // Names and values are length-prefixed: ("ab","c") is not ("a","bc").
  EXPECT_NE(Fingerprint().Add("ab", "c").Digest(), Fingerprint().Add("a", "bc").Digest());
}

TEST(FingerprintTest, ContentFingerprintsAgreeAcrossMountPoints) {
  ScratchDir a("fp_mount_a"), b("fp_mount_b");
  WriteFileAtomically(a / "in.bin", std::string("same bytes"));
  WriteFileAtomically(b / "in.bin", std::string("same bytes"));
  EXPECT_EQ(Fingerprint(a.path()).AddFileContents(a / "in.bin").Digest(),
            Fingerprint(b.path() + "/").AddFileContents(b / "in.bin").Digest());
  WriteFileAtomically(b / "in.bin", std::string("other bytes"));
  EXPECT_NE(Fingerprint(a.path()).AddFileContents(a / "in.bin").Digest(),
            Fingerprint(b.path()).AddFileContents(b / "in.bin").Digest());
}

}  // namespace
}  // namespace hullcap
