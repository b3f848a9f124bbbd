#include "session/occupancy_io.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>

namespace hullcap {

namespace {

// Eight voxels at a time (a hull fills a few per cent of the capture volume's grid, so scans are
// mostly over empty space): the high bit of each byte of the result is set where the byte is not 0.
inline std::uint64_t NonZeroBytes(const std::uint8_t* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  constexpr std::uint64_t low7 = 0x7F7F7F7F7F7F7F7FULL;
  return (((w & low7) + low7) | w) & ~low7;
}

// The first index in [from, n) whose voxel is (occupied) or is not (!occupied) set; n if none.
std::size_t NextWhere(const std::uint8_t* v, std::size_t from, std::size_t n, bool occupied) {
  std::size_t i = from;
  for (; i + 8 <= n; i += 8) {
    const std::uint64_t m = occupied ? NonZeroBytes(v + i) : ~NonZeroBytes(v + i) & ~0x7F7F7F7F7F7F7F7FULL;
    if (m) return i + std::size_t(__builtin_ctzll(m) >> 3);
  }
  for (; i < n; ++i)
    if ((v[i] != 0) == occupied) return i;
  return n;
}

}  // namespace

std::int64_t OccupancyGrid::OccupiedCount() const {
  const std::uint8_t* v = occupied.data();
  const std::size_t n = occupied.size();
  std::int64_t count = 0;
  std::size_t i = 0;
  // The eight high bits summed by one multiply (no popcount instruction in the baseline x86-64).
  for (; i + 8 <= n; i += 8) count += std::int64_t(((NonZeroBytes(v + i) >> 7) * 0x0101010101010101ULL) >> 56);
  for (; i < n; ++i) count += v[i] != 0;
  return count;
}

bool OccupancyGrid::OccupiedBounds(Eigen::Vector3i* lo, Eigen::Vector3i* hi) const {
  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  *lo = Eigen::Vector3i(nx, ny, nz);
  *hi = Eigen::Vector3i(-1, -1, -1);
  if (std::int64_t(occupied.size()) != grid.Count() || nx <= 0) return false;
  const std::uint8_t* v = occupied.data();
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      const std::size_t row = std::size_t(grid.Index(0, j, k));
      const std::size_t first = NextWhere(v, row, row + std::size_t(nx), true);
      if (first == row + std::size_t(nx)) continue;
      std::size_t last = row + std::size_t(nx) - 1;
      while (!v[last]) --last;
      *lo = lo->cwiseMin(Eigen::Vector3i(int(first - row), j, k));
      *hi = hi->cwiseMax(Eigen::Vector3i(int(last - row), j, k));
    }
  return hi->x() >= 0;
}

void SaveOccupancy(const OccupancyGrid& occ, const std::string& path) {
  if (std::int64_t(occ.occupied.size()) != occ.grid.Count())
    throw InputError("occupancy for '" + path + "' has " + std::to_string(occ.occupied.size()) +
                     " voxels but its grid has " + std::to_string(occ.grid.Count()));
  // Runs alternate empty/occupied from empty; a run may be empty only as the first one.
  std::vector<std::uint32_t> runs;
  const std::uint8_t* v = occ.occupied.data();
  const std::size_t n = occ.occupied.size();
  bool occupied = false;
  for (std::size_t at = 0;;) {
    const std::size_t next = NextWhere(v, at, n, !occupied);
    runs.push_back(std::uint32_t(next - at));
    if (next == n) break;
    at = next;
    occupied = !occupied;
  }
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
