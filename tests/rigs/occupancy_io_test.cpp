#include "rigs/input_error.h"
#include "rigs/occupancy_io.h"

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

}  // namespace
}  // namespace hullcap
