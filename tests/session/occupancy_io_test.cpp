#include "common/input_error.h"
#include "session/occupancy_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

namespace hullcap {
namespace {

TEST(OccupancyIo, RoundTripIsExact) {
  CaptureVolume vol;
  OccupancyGrid occ;
  occ.grid = VoxelGrid::Over(vol, 0.05);
  EXPECT_EQ(occ.grid.dims, Eigen::Vector3i(40, 40, 44));
  std::mt19937 rng(3);
  occ.occupied.resize(occ.grid.Count());
  for (auto& v : occ.occupied) v = (rng() % 7) == 0;
  const std::string path = (std::filesystem::temp_directory_path() / "hullcap_occ_test.occ").string();
  SaveOccupancy(occ, path);
  const OccupancyGrid back = LoadOccupancy(path);
  EXPECT_EQ(back.grid.dims, occ.grid.dims);
  EXPECT_EQ(back.grid.origin, occ.grid.origin);
  EXPECT_EQ(back.grid.voxel_size, occ.grid.voxel_size);
  EXPECT_EQ(back.occupied, occ.occupied);
  // Truncation is detected and named.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 4);
  try {
    LoadOccupancy(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::filesystem::remove(path);
}

// A header's dims size the voxel array: dims whose product overflows or exceeds what a hull file may
// hold, and runs that do not cover the grid, are refused before anything is allocated.
TEST(OccupancyIo, RefusesGridsTheDataCannotBack) {
  const std::string head = "hullcap-occupancy/1\n";
  auto file = [&](const std::string& dims, const std::string& runs) {
    return head + R"({"origin":[0,0,0],"voxel_size":0.01,"dims":)" + dims + R"(,"encoding":"rle32","occupied":0})" +
           "\n" + runs;
  };
  const std::string one_run("\x06\x00\x00\x00", 4);  // 6 empty voxels
  EXPECT_EQ(ParseOccupancy(file("[3,2,1]", one_run), "a.occ").grid.Count(), 6);
  EXPECT_THROW(ParseOccupancy(file("[-2147483649,2,1]", one_run), "a.occ"), InputError);
  EXPECT_THROW(ParseOccupancy(file("[2000000,2000000,2000000]", one_run), "a.occ"), InputError);
  EXPECT_THROW(ParseOccupancy(file("[3.5,2,1]", one_run), "a.occ"), InputError);
  EXPECT_THROW(ParseOccupancy(file("[1024,1024,512]", one_run), "a.occ"), InputError);  // runs cover 6 voxels
  try {
    ParseOccupancy(file("[2000000,2000000,2000000]", one_run), "hulls/000001.occ");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hulls/000001.occ"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dims"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hullcap
