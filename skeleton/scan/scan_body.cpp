#include "skeleton/scan/scan_body.h"

#include "common/input_error.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace hullcap {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Runs of occupied voxels along x, per (y, z) row: the unit of the connected-component labelling.
struct Run {
  int j, k, i0, i1;  // inclusive
};

int Find(std::vector<int>& parent, int a) {
  while (parent[a] != a) a = parent[a] = parent[parent[a]];
  return a;
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

const char* ToString(ScanStatus status) {
  switch (status) {
    case ScanStatus::kOk: return "ok";
    case ScanStatus::kEmptyHull: return "empty_hull";
    case ScanStatus::kTwoPeople: return "two_people";
    case ScanStatus::kTouchesBoundary: return "touches_boundary";
    case ScanStatus::kImplausibleBody: return "implausible_body";
    case ScanStatus::kNotFacing: return "not_facing";
    case ScanStatus::kArmTouchesTorso: return "arm_touches_torso";
    case ScanStatus::kLegsTogether: return "legs_together";
    case ScanStatus::kFeatureNotFound: return "feature_not_found";
    case ScanStatus::kImplausibleTemplate: return "implausible_template";
  }
  return "?";
}

std::string ScanBodyOptions::Check() const {
  if (!scan_facing.allFinite() || std::hypot(scan_facing.x(), scan_facing.y()) < 1e-6)
    return "scan_facing must be a finite, horizontal direction.";
  if (!(facing_tolerance_deg > 0 && facing_tolerance_deg <= 180)) return "facing_tolerance_deg must be in (0, 180].";
  if (!(min_body_volume_m3 > 0)) return "min_body_volume_m3 must be positive.";
  if (!(second_person_fraction > 0 && second_person_fraction <= 1)) return "second_person_fraction must be in (0, 1].";
  if (!(min_height > 0 && max_height > min_height)) return "min_height must be positive and below max_height.";
  if (!(min_spread_ratio >= 1)) return "min_spread_ratio must be at least 1.";
  if (!(min_feet_offset >= 0)) return "min_feet_offset must not be negative.";
  return "";
}

std::vector<std::string> TouchedFaces(const OccupancyGrid& occ, bool include_floor) {
  const Eigen::Vector3i& n = occ.grid.dims;
  bool touch[6] = {false, false, false, false, false, false};
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j) {
      const std::uint8_t* row = occ.occupied.data() + occ.grid.Index(0, j, k);
      for (int i = 0; i < n.x(); ++i) {
        if (!row[i]) continue;
        if (i == 0) touch[0] = true;
        if (i == n.x() - 1) touch[1] = true;
        if (j == 0) touch[2] = true;
        if (j == n.y() - 1) touch[3] = true;
        if (k == 0) touch[4] = true;
        if (k == n.z() - 1) touch[5] = true;
      }
    }
  static const char* const kNames[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};
  std::vector<std::string> out;
  for (int f = 0; f < 6; ++f)
    if (touch[f] && (f != 4 || include_floor)) out.push_back(kNames[f]);
  return out;
}

ScanBody ExtractScanBody(const OccupancyGrid& hull, const ScanBodyOptions& options) {
  if (const std::string problem = options.Check(); !problem.empty())
    throw InputError("scan body options: " + problem);
  if (std::int64_t(hull.occupied.size()) != hull.grid.Count())
    throw InputError("scan hull: the occupancy has " + std::to_string(hull.occupied.size()) +
                     " voxels but its grid has " + std::to_string(hull.grid.Count()) + ".");
  ScanBody out;
  const VoxelGrid& g = hull.grid;
  const Eigen::Vector3i n = g.dims;
  const double s = g.voxel_size;

  // 1. Runs and their 6-connected components (union-find over runs of adjacent rows).
  std::vector<Run> runs;
  std::vector<int> row_first(std::size_t(n.y()) * n.z() + 1, 0);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j) {
      row_first[std::size_t(k) * n.y() + j] = int(runs.size());
      const std::uint8_t* row = hull.occupied.data() + g.Index(0, j, k);
      for (int i = 0; i < n.x();) {
        if (!row[i]) {
          ++i;
          continue;
        }
        int e = i;
        while (e + 1 < n.x() && row[e + 1]) ++e;
        runs.push_back({j, k, i, e});
        i = e + 1;
      }
    }
  row_first.back() = int(runs.size());
  if (runs.empty()) {
    out.status = ScanStatus::kEmptyHull;
    out.reason = "The scan hull is empty: no voxel is occupied. Check the silhouettes (is the performer in the "
                 "capture volume, and did keying find them?).";
    return out;
  }
  std::vector<int> parent(runs.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto row_range = [&](int j, int k) {
    const std::size_t r = std::size_t(k) * n.y() + j;
    return std::pair<int, int>(row_first[r], row_first[r + 1]);
  };
  for (int r = 0; r < int(runs.size()); ++r) {
    const Run& a = runs[r];
    for (int which = 0; which < 2; ++which) {
      const int j = which == 0 ? a.j - 1 : a.j, k = which == 0 ? a.k : a.k - 1;
      if (j < 0 || k < 0) continue;
      auto [b0, b1] = row_range(j, k);
      for (int b = b0; b < b1; ++b) {
        if (runs[b].i1 < a.i0) continue;
        if (runs[b].i0 > a.i1) break;
        const int ra = Find(parent, r), rb = Find(parent, b);
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }
  std::vector<std::int64_t> size(runs.size(), 0);
  for (int r = 0; r < int(runs.size()); ++r) size[Find(parent, r)] += runs[r].i1 - runs[r].i0 + 1;
  std::vector<int> roots;
  for (int r = 0; r < int(runs.size()); ++r)
    if (parent[r] == r) roots.push_back(r);
  std::sort(roots.begin(), roots.end(), [&](int a, int b) { return size[a] > size[b]; });
  for (std::size_t c = 0; c < roots.size() && c < 8; ++c) out.component_voxels.push_back(size[roots[c]]);
  const int body_root = roots[0];
  out.body_voxels = size[body_root];
  out.body_volume_m3 = double(out.body_voxels) * g.VoxelVolume();
  if (out.body_volume_m3 < options.min_body_volume_m3) {
    out.status = ScanStatus::kEmptyHull;
    out.reason = "The scan hull holds no body: its largest connected part is only " +
                 Fixed(out.body_volume_m3 * 1000.0, 1) + " litres (a person is at least " +
                 Fixed(options.min_body_volume_m3 * 1000.0, 0) + "). Check the silhouettes and the carving.";
    return out;
  }
  if (roots.size() > 1) {
    const std::int64_t second = size[roots[1]];
    if (double(second) >= options.second_person_fraction * double(out.body_voxels)) {
      out.status = ScanStatus::kTwoPeople;
      out.reason = "The scan hull holds two people (or a person and a large object): a second separate body of " +
                   Fixed(double(second) * g.VoxelVolume() * 1000.0, 0) + " litres stands beside the performer's " +
                   Fixed(out.body_volume_m3 * 1000.0, 0) +
                   " litres. Only the performer may be in the capture volume during a scan.";
      return out;
    }
    std::int64_t debris = 0;
    for (std::size_t c = 1; c < roots.size(); ++c) debris += size[roots[c]];
    out.warnings.push_back(std::to_string(roots.size() - 1) + " small separate part(s) of the hull (" +
                           Fixed(double(debris) * g.VoxelVolume() * 1000.0, 2) + " litres) were dropped.");
  }

  // 2. The body component on a cropped grid.
  Eigen::Vector3i lo = n, hi = Eigen::Vector3i::Constant(-1);
  for (int r = 0; r < int(runs.size()); ++r) {
    if (Find(parent, r) != body_root) continue;
    const Run& a = runs[r];
    lo = lo.cwiseMin(Eigen::Vector3i(a.i0, a.j, a.k));
    hi = hi.cwiseMax(Eigen::Vector3i(a.i1, a.j, a.k));
  }
  {
    // Touching faces of the full grid.
    bool touch[6] = {lo.x() == 0, hi.x() == n.x() - 1, lo.y() == 0, hi.y() == n.y() - 1, lo.z() == 0, hi.z() == n.z() - 1};
    static const char* const kNames[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};
    for (int f = 0; f < 6; ++f)
      if (touch[f] && (f != 4 || options.floor_is_boundary)) out.touched_faces.push_back(kNames[f]);
  }
  const Eigen::Vector3i clo = (lo.array() - 1).max(0).matrix();  // one empty voxel around where possible
  const Eigen::Vector3i chi = (hi.array() + 1).min(n.array() - 1).matrix();
  OccupancyGrid& body = out.body;
  body.grid.voxel_size = s;
  body.grid.origin = g.origin + s * clo.cast<double>();
  body.grid.dims = chi - clo + Eigen::Vector3i::Ones();
  body.occupied.assign(std::size_t(body.grid.Count()), 0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double sxx = 0, sxy = 0, syy = 0;
  for (int r = 0; r < int(runs.size()); ++r) {
    if (Find(parent, r) != body_root) continue;
    const Run& a = runs[r];
    std::uint8_t* row = body.occupied.data() + body.grid.Index(a.i0 - clo.x(), a.j - clo.y(), a.k - clo.z());
    std::fill(row, row + (a.i1 - a.i0 + 1), std::uint8_t(1));
    for (int i = a.i0; i <= a.i1; ++i) {
      const Eigen::Vector3d c = g.Centre(i, a.j, a.k);
      sum += c;
    }
  }
  out.centroid = sum / double(out.body_voxels);
  for (int r = 0; r < int(runs.size()); ++r) {
    if (Find(parent, r) != body_root) continue;
    const Run& a = runs[r];
    for (int i = a.i0; i <= a.i1; ++i) {
      const Eigen::Vector3d c = g.Centre(i, a.j, a.k) - out.centroid;
      sxx += c.x() * c.x();
      sxy += c.x() * c.y();
      syy += c.y() * c.y();
    }
  }
  out.bbox_min = g.origin + s * lo.cast<double>();
  out.bbox_max = g.origin + s * (hi + Eigen::Vector3i::Ones()).cast<double>();
  out.height = out.bbox_max.z() - out.bbox_min.z();

  if (!out.touched_faces.empty()) {
    std::string faces;
    for (const std::string& f : out.touched_faces) faces += (faces.empty() ? "" : ", ") + f;
    out.status = ScanStatus::kTouchesBoundary;
    out.reason = "The scan hull is cut off: the body reaches the capture volume's boundary (" + faces +
                 " face). Ask the performer to stand in the middle of the volume, arms within it, and scan again.";
    return out;
  }
  if (out.height < options.min_height || out.height > options.max_height) {
    out.status = ScanStatus::kImplausibleBody;
    out.reason = "The scanned body is " + Fixed(out.height, 2) + " m tall; a standing adult between " +
                 Fixed(options.min_height, 2) + " and " + Fixed(options.max_height, 2) + " m was expected.";
    return out;
  }

  // 3. Floor-plane PCA: the left-right axis is the direction of largest spread.
  Eigen::Matrix2d C;
  C << sxx, sxy, sxy, syy;
  C /= double(out.body_voxels);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(C);
  const Eigen::Vector2d lateral = eig.eigenvectors().col(1);  // largest eigenvalue last
  out.spread_ratio = eig.eigenvalues()(1) / std::max(1e-12, eig.eigenvalues()(0));
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d forward = up.cross(Eigen::Vector3d(lateral.x(), lateral.y(), 0)).normalized();

  // Front or back: the feet (lowest 4 cm) point forward from the shins (12..40 cm up).
  const double floor = out.bbox_min.z();
  double foot_sum = 0, shin_sum = 0;
  std::int64_t foot_n = 0, shin_n = 0;
  for (int k = lo.z(); k <= hi.z(); ++k) {
    const double z = g.origin.z() + (k + 0.5) * s - floor;
    const bool foot = z < 0.04, shin = z > 0.12 && z < 0.40;
    if (!foot && !shin) continue;
    for (int j = lo.y(); j <= hi.y(); ++j) {
      const std::uint8_t* row = body.occupied.data() + body.grid.Index(0, j - clo.y(), k - clo.z());
      for (int i = lo.x(); i <= hi.x(); ++i) {
        if (!row[i - clo.x()]) continue;
        const double f = (g.Centre(i, j, k) - out.centroid).dot(forward);
        if (foot) foot_sum += f, ++foot_n;
        else shin_sum += f, ++shin_n;
      }
    }
  }
  const Eigen::Vector3d facing = Eigen::Vector3d(options.scan_facing.x(), options.scan_facing.y(), 0).normalized();
  if (foot_n > 0 && shin_n > 0) out.feet_offset = foot_sum / double(foot_n) - shin_sum / double(shin_n);
  if (std::abs(out.feet_offset) >= options.min_feet_offset) {
    if (out.feet_offset < 0) forward = -forward, out.feet_offset = -out.feet_offset;
  } else {
    if (forward.dot(facing) < 0) forward = -forward;
    out.warnings.push_back("The feet do not show which way the performer faces (they reach only " +
                           Fixed(std::abs(out.feet_offset) * 100.0, 1) +
                           " cm ahead of the shins); the studio's scan direction was assumed.");
  }
  out.forward = forward;
  out.up = up;
  out.right = forward.cross(up).normalized();
  out.facing_error_deg = std::acos(std::clamp(forward.dot(facing), -1.0, 1.0)) * 180.0 / kPi;
  if (out.spread_ratio < options.min_spread_ratio) {
    out.status = ScanStatus::kNotFacing;
    out.reason = "The performer's frontal plane cannot be found: the body is about as deep as it is wide (spread "
                 "ratio " + Fixed(out.spread_ratio, 2) + ", at least " + Fixed(options.min_spread_ratio, 2) +
                 " needed). Ask the performer to stand in the scan pose: arms spread 30 to 45 degrees, legs apart.";
    return out;
  }
  if (out.facing_error_deg > options.facing_tolerance_deg) {
    out.status = ScanStatus::kNotFacing;
    out.reason = "The performer does not face the studio's scan direction: they face " +
                 Fixed(out.facing_error_deg, 0) + " degrees away from it (at most " +
                 Fixed(options.facing_tolerance_deg, 0) + " allowed). Ask them to face the marked front and scan again.";
    return out;
  }
  return out;
}

}  // namespace hullcap
