#include "session/occupancy_io.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>

namespace hullcap {

std::int64_t OccupancyGrid::OccupiedCount() const {
  std::int64_t n = 0;
  for (std::uint8_t v : occupied) n += v != 0;
  return n;
}

void SaveOccupancy(const OccupancyGrid& occ, const std::string& path) {
  if (std::int64_t(occ.occupied.size()) != occ.grid.Count())
    throw InputError("occupancy for '" + path + "' has " + std::to_string(occ.occupied.size()) +
                     " voxels but its grid has " + std::to_string(occ.grid.Count()));
  std::vector<std::uint32_t> runs;
  std::uint8_t state = 0;
  std::uint32_t run = 0;
  for (std::uint8_t v : occ.occupied) {
    const std::uint8_t b = v != 0;
    if (b != state) {
      runs.push_back(run);
      run = 0;
      state = b;
    }
    ++run;
  }
  runs.push_back(run);
  nlohmann::json header;
  const auto& g = occ.grid;
  header["origin"] = {g.origin.x(), g.origin.y(), g.origin.z()};
  header["voxel_size"] = g.voxel_size;
  header["dims"] = {g.dims.x(), g.dims.y(), g.dims.z()};
  header["encoding"] = "rle32";
  header["occupied"] = occ.OccupiedCount();
  std::string out = "hullcap-occupancy/1\n" + header.dump() + "\n";
  const std::size_t at = out.size();
  out.resize(at + runs.size() * 4);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::uint32_t r = runs[i];
    const unsigned char b[4] = {std::uint8_t(r), std::uint8_t(r >> 8), std::uint8_t(r >> 16), std::uint8_t(r >> 24)};
    std::memcpy(&out[at + 4 * i], b, 4);
  }
  WriteFileAtomically(path, out);
}

OccupancyGrid LoadOccupancy(const std::string& path) { return ParseOccupancy(ReadFile(path), path); }

OccupancyGrid ParseOccupancy(const std::string& data, const std::string& path) {
  auto fail = [&](const std::string& why) -> OccupancyGrid {
    throw InputError("occupancy file '" + path + "': " + why);
  };
  const std::string magic = "hullcap-occupancy/1\n";
  if (data.compare(0, magic.size(), magic) != 0) return fail("not a hullcap-occupancy/1 file");
  const std::size_t eol = data.find('\n', magic.size());
  if (eol == std::string::npos) return fail("truncated header");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(data.substr(magic.size(), eol - magic.size()));
  } catch (const std::exception& e) {
    return fail(std::string("bad header (") + e.what() + ")");
  }
  OccupancyGrid occ;
  std::int64_t dims[3] = {0, 0, 0};
  try {
    const auto& o = h.at("origin");
    const auto& d = h.at("dims");
    occ.grid.origin = Eigen::Vector3d(o.at(0).get<double>(), o.at(1).get<double>(), o.at(2).get<double>());
    occ.grid.voxel_size = h.at("voxel_size").get<double>();
    for (int k = 0; k < 3; ++k) {
      if (!d.at(k).is_number_integer()) return fail("header field 'dims' must hold 3 integers");
      dims[k] = d.at(k).get<std::int64_t>();
    }
    if (h.at("encoding") != "rle32") return fail("unknown encoding");
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("header field missing or mistyped (") + e.what() + ")");
  }
  if (!(occ.grid.voxel_size > 0) || !std::isfinite(occ.grid.voxel_size) || !occ.grid.origin.allFinite() ||
      dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0)
    return fail("bad grid in header");
  // Checked before the product is formed (it could overflow) and before anything is allocated: the
  // grid sizes the voxel array, so it must be one a studio machine can hold.
  constexpr std::int64_t kMaxVoxels = std::int64_t(1) << 30;
  if (dims[0] > kMaxVoxels || dims[1] > kMaxVoxels / dims[0] || dims[2] > kMaxVoxels / (dims[0] * dims[1]))
    return fail("header field 'dims' [" + std::to_string(dims[0]) + ", " + std::to_string(dims[1]) + ", " +
                std::to_string(dims[2]) + "] makes more than " + std::to_string(kMaxVoxels) + " voxels");
  occ.grid.dims = Eigen::Vector3i(int(dims[0]), int(dims[1]), int(dims[2]));
  const std::int64_t total = occ.grid.Count();
  const std::size_t body = data.size() - eol - 1;
  if (body % 4 != 0) return fail("truncated run data");
  auto run = [&](std::size_t i) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(&data[eol + 1 + 4 * i]);
    return std::uint32_t(b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint32_t(b[3]) << 24));
  };
  // The runs must cover the grid exactly before the grid is allocated.
  std::int64_t pos = 0;
  for (std::size_t i = 0; i < body / 4; ++i) {
    pos += run(i);
    if (pos > total) return fail("runs exceed the grid");
  }
  if (pos != total) return fail("runs cover " + std::to_string(pos) + " of " + std::to_string(total) + " voxels (truncated?)");
  occ.occupied.assign(std::size_t(total), 0);
  pos = 0;
  std::uint8_t state = 0;
  for (std::size_t i = 0; i < body / 4; ++i) {
    const std::uint32_t r = run(i);
    if (state) std::memset(&occ.occupied[std::size_t(pos)], 1, r);
    pos += r;
    state ^= 1;
  }
  return occ;
}

}  // namespace hullcap
