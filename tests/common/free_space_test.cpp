#include "common/free_space.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace hullcap {
namespace {

namespace fs = std::filesystem;

class FreeSpaceTest : public ::testing::Test {
 protected:
  void TearDown() override { ::unsetenv("HULLCAP_FREE_SPACE_BYTES"); }
};

// The real disk: a folder that does not exist yet is measured at its nearest existing ancestor.
TEST_F(FreeSpaceTest, MeasuresTheDiskOfTheNearestExistingFolder) {
  const fs::path missing = fs::temp_directory_path() / "hullcap_free_space_test" / "not" / "yet";
  const FreeSpace here = FreeSpaceAt(fs::temp_directory_path().string());
  const FreeSpace there = FreeSpaceAt(missing.string());
  ASSERT_TRUE(here.known);
  ASSERT_TRUE(there.known);
  EXPECT_GT(there.available, 0u);
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_NO_THROW(RequireFreeSpace(missing.string(), 1000, "a small file"));
}

// A full disk (stood in for by HULLCAP_FREE_SPACE_BYTES): the refusal names the folder, what was to
// be written, both figures and what to do.
TEST_F(FreeSpaceTest, RefusesWhenTheEstimateDoesNotFit) {
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "300000000", 1);
  EXPECT_NO_THROW(RequireFreeSpace("/data/take1", 200'000'000, "the silhouettes of 300 frames"));
  try {
    RequireFreeSpace("/data/take1", 1'200'000'000, "the silhouettes of 300 frames");
    FAIL() << "no refusal";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/data/take1"), std::string::npos) << m;
    EXPECT_NE(m.find("the silhouettes of 300 frames"), std::string::npos) << m;
    EXPECT_NE(m.find("1.3 GB is needed"), std::string::npos) << m;  // with the 64 MiB margin
    EXPECT_NE(m.find("300.0 MB is free"), std::string::npos) << m;
    EXPECT_NE(m.find("write the output elsewhere"), std::string::npos) << m;
  }
  // The margin counts: 250 MB free is not enough for 200 MB.
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "250000000", 1);
  EXPECT_THROW(RequireFreeSpace("/data/take1", 200'000'000, "x"), InputError);
  // A value that is not a number is ignored (the real disk is asked).
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "lots", 1);
  EXPECT_TRUE(FreeSpaceAt("/").known);
  EXPECT_NE(FreeSpaceAt("/").available, 0u);
}

TEST_F(FreeSpaceTest, FormatsBytesForPeople) {
  EXPECT_EQ(FormatBytes(512), "512 bytes");
  EXPECT_EQ(FormatBytes(4'200), "4 kB");
  EXPECT_EQ(FormatBytes(12'340'000), "12.3 MB");
  EXPECT_EQ(FormatBytes(1'264'000'000), "1.3 GB");
}

}  // namespace
}  // namespace hullcap
