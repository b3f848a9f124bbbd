// PathWithin (common/path_within.h): inside by whole components, through symbolic links.
#include "common/path_within.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace hullcap {
namespace {

namespace fs = std::filesystem;

TEST(PathWithin, WholeComponentsThroughLinks) {
  const fs::path root = fs::temp_directory_path() / ("hullcap_path_within_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "build" / "bin");
  fs::create_directories(root / "build-other");
  fs::create_symlink(root / "build", root / "link");
  EXPECT_TRUE(PathWithin(root / "build" / "bin" / "hullcap", root / "build"));
  EXPECT_TRUE(PathWithin(root / "build" / "bin", root / "build/"));           // a trailing separator
  EXPECT_TRUE(PathWithin(root / "link" / "bin" / "hullcap", root / "build"));  // through the link
  EXPECT_TRUE(PathWithin(root / "build" / "x", root / "link"));
  EXPECT_FALSE(PathWithin(root / "build-other" / "hullcap", root / "build"));  // a longer name is not inside
  EXPECT_FALSE(PathWithin(root / "build" / ".." / "hullcap", root / "build"));
  EXPECT_FALSE(PathWithin(root, root / "build"));
  EXPECT_FALSE(PathWithin(root / "build", ""));
  fs::remove_all(root);
}

}  // namespace
}  // namespace hullcap
