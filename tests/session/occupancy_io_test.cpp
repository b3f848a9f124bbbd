#include "common/input_error.h"
#include "session/occupancy_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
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

// The eight-at-a-time count, bounds and runs against one voxel at a time, on grids whose runs and
// occupied voxels fall on and off word boundaries, with values other than 1 counted as occupied.
TEST(OccupancyIo, CountBoundsAndRunsMatchAVoxelByVoxelReading) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    OccupancyGrid occ;
    occ.grid.origin = Eigen::Vector3d(0.1, -0.2, 0);
    occ.grid.voxel_size = 0.01;
    occ.grid.dims = Eigen::Vector3i(1 + int(rng() % 29), 1 + int(rng() % 7), 1 + int(rng() % 5));
    occ.occupied.assign(std::size_t(occ.grid.Count()), 0);
    const int kind = trial % 4;  // sparse, runs, everything, nothing
    for (std::size_t i = 0; i < occ.occupied.size(); ++i) {
      if (kind == 0 && rng() % 9 == 0) occ.occupied[i] = std::uint8_t(1 + rng() % 255);
      if (kind == 1 && (i / (1 + trial % 13)) % 2 == std::size_t(trial % 2)) occ.occupied[i] = 1;
      if (kind == 2) occ.occupied[i] = 1;
    }
    std::int64_t count = 0;
    Eigen::Vector3i lo(occ.grid.dims), hi(-1, -1, -1);
    for (int k = 0; k < occ.grid.dims.z(); ++k)
      for (int j = 0; j < occ.grid.dims.y(); ++j)
        for (int i = 0; i < occ.grid.dims.x(); ++i)
          if (occ.occupied[std::size_t(occ.grid.Index(i, j, k))]) {
            ++count;
            lo = lo.cwiseMin(Eigen::Vector3i(i, j, k));
            hi = hi.cwiseMax(Eigen::Vector3i(i, j, k));
          }
    EXPECT_EQ(occ.OccupiedCount(), count) << "trial " << trial;
    Eigen::Vector3i blo, bhi;
    EXPECT_EQ(occ.OccupiedBounds(&blo, &bhi), count > 0) << "trial " << trial;
    if (count > 0) {
      EXPECT_EQ(blo, lo) << "trial " << trial;
      EXPECT_EQ(bhi, hi) << "trial " << trial;
    }
    // The file's runs: alternating from empty, only the first may be 0, covering the grid.
    const std::string path = (std::filesystem::temp_directory_path() / "hullcap_occ_runs_test.occ").string();
    SaveOccupancy(occ, path);
    std::vector<std::uint32_t> expect;
    bool state = false;
    std::uint32_t run = 0;
    for (std::uint8_t v : occ.occupied) {
      if ((v != 0) != state) {
        expect.push_back(run);
        run = 0;
        state = !state;
      }
      ++run;
    }
    expect.push_back(run);
    std::string bytes;
    {
      std::FILE* f = std::fopen(path.c_str(), "rb");
      ASSERT_NE(f, nullptr);
      char buf[4096];
      for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.append(buf, n);
      std::fclose(f);
    }
    const std::size_t body = bytes.find('\n', bytes.find('\n') + 1) + 1;
    ASSERT_EQ(bytes.size() - body, expect.size() * 4) << "trial " << trial;
    for (std::size_t r = 0; r < expect.size(); ++r) {
      const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + body + 4 * r);
      EXPECT_EQ(std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24,
                expect[r])
          << "trial " << trial << " run " << r;
    }
    const OccupancyGrid back = LoadOccupancy(path);
    for (std::size_t i = 0; i < occ.occupied.size(); ++i) ASSERT_EQ(back.occupied[i] != 0, occ.occupied[i] != 0);
    std::filesystem::remove(path);
  }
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
