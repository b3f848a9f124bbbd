#include "carve/carve_frameset.h"

#include "carve/dense_carver.h"
#include "carve/hull_mesh.h"
#include "carve/hull_surface.h"
#include "carve/mesh_topology.h"
#include "carve/octree_carver.h"
#include "common/input_error.h"
#include "rigs/voxel_grid.h"

#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <optional>

namespace hullcap {

const char* ToString(CarveStatus status) {
  switch (status) {
    case CarveStatus::kOk: return "ok";
    case CarveStatus::kEmptyHull: return "empty_hull";
    case CarveStatus::kTouchesBoundary: return "touches_boundary";
    case CarveStatus::kTooFewSilhouettes: return "too_few_silhouettes";
  }
  return "?";
}

std::string CarveResult::Summary() const {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s: %lld voxels (%.1f L), %lld surface points, %zu triangles, area %.3f m2, %d cameras",
                ToString(status), (long long)occupied_voxels, 1000.0 * volume_m3, (long long)surface_voxels,
                mesh.triangles.size(), surface_area_m2, cameras_used);
  std::string s = buf;
  if (suspect_camera >= 0) {
    std::snprintf(buf, sizeof buf, ", suspect %s (%.1f%% of the hull rejected)", cameras[suspect_camera].camera.c_str(),
                  100.0 * cameras[suspect_camera].disagreement);
    s += buf;
  }
  std::snprintf(buf, sizeof buf, "; carve %.1f ms, surface %.1f ms, mesh %.1f ms", carve_ms, surface_ms, mesh_ms);
  s += buf;
  if (!reason.empty()) s += " - " + reason;
  return s;
}

namespace {
double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

CarveResult CarveFrameset(const Rig& rig, const std::vector<cv::Mat>& silhouettes, const CarveOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("carve options: " + err);
  if (int(silhouettes.size()) != rig.CameraCount())
    throw InputError("carving needs one silhouette per camera: the rig has " + std::to_string(rig.CameraCount()) +
                     " cameras, " + std::to_string(silhouettes.size()) + " silhouettes were given");
  const auto t0 = std::chrono::steady_clock::now();
  CarveResult result;
  const VoxelGrid grid = VoxelGrid::Over(rig.capture_volume, options.voxel_size);
  const int n = rig.CameraCount();

  // Per-camera views (integral images) in parallel; wrong input throws with the camera's name.
  std::vector<std::optional<SilhouetteView>> slots(static_cast<std::size_t>(n));
  std::vector<cv::Mat> dilated(static_cast<std::size_t>(n));
  std::vector<std::string> errors(static_cast<std::size_t>(n));
  tbb::parallel_for(0, n, [&](int c) {
    try {
      if (silhouettes[c].empty()) {
        slots[c] = SilhouetteView(rig.cameras[c]);
        return;
      }
      dilated[c] = silhouettes[c];
      if (options.dilate_pixels > 0 && silhouettes[c].type() == CV_8UC1) {
        dilated[c] = cv::Mat();  // a new buffer: never write into the caller's mask
        cv::dilate(silhouettes[c], dilated[c], cv::Mat(), cv::Point(-1, -1), options.dilate_pixels);
      }
      slots[c] = SilhouetteView(rig.cameras[c], dilated[c], float(options.accept_threshold));
    } catch (const InputError& e) {
      errors[c] = e.what();
    }
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw InputError(e);
  std::vector<SilhouetteView> views;
  views.reserve(std::size_t(n));
  for (auto& s : slots) views.push_back(*s);

  result.cameras.resize(std::size_t(n));
  for (int c = 0; c < n; ++c) {
    result.cameras[c].camera = rig.cameras[c].name;
    result.cameras[c].used = views[c].known();
    result.cameras_used += views[c].known();
    if (!views[c].known())
      result.warnings.push_back("camera " + rig.cameras[c].name + " has no usable silhouette: treated as unknown");
  }
  if (result.cameras_used < options.min_views) {
    result.occupancy.grid = grid;
    result.occupancy.occupied.assign(std::size_t(grid.Count()), 0);
    result.status = CarveStatus::kTooFewSilhouettes;
    result.reason = "only " + std::to_string(result.cameras_used) + " of " + std::to_string(n) +
                    " cameras have a usable silhouette; carving needs at least " + std::to_string(options.min_views);
    result.carve_ms = MsSince(t0);
    return result;
  }

  const CarveRule rule{options.max_rejections, options.min_views};
  CarveVotes votes = options.carver == CarverKind::kDense ? CarveDense(grid, views, rule)
                                                          : CarveOctree(grid, views, rule, options.top_cell_voxels);
  result.occupancy = std::move(votes.occupancy);
  result.carve_ms = MsSince(t0);

  // Figures: count, bounding box, faces of the volume the hull reaches (the carver tracked them).
  result.occupied_voxels = votes.occupied;
  const Eigen::Vector3i lo = votes.lo, hi = votes.hi;
  result.volume_m3 = double(result.occupied_voxels) * grid.VoxelVolume();
  if (result.occupied_voxels > 0) {
    result.bbox_min = grid.origin + grid.voxel_size * lo.cast<double>();
    result.bbox_max = grid.origin + grid.voxel_size * (hi.array() + 1).matrix().cast<double>();
    const char* names[6] = {"-x", "+x", "-y", "+y", "-z", "+z"};
    for (int axis = 0; axis < 3; ++axis) {
      if (lo[axis] == 0 && (axis != 2 || options.floor_is_boundary)) result.touched_faces.push_back(names[2 * axis]);
      if (hi[axis] == grid.dims[axis] - 1) result.touched_faces.push_back(names[2 * axis + 1]);
    }
  }
  for (int c = 0; c < n; ++c) {
    result.cameras[c].votes_against = votes.votes_against[c];
    result.cameras[c].disagreement =
        result.occupied_voxels ? double(votes.votes_against[c]) / double(result.occupied_voxels) : 0.0;
    if (result.cameras[c].disagreement > options.suspect_fraction &&
        (result.suspect_camera < 0 || result.cameras[c].disagreement > result.cameras[result.suspect_camera].disagreement))
      result.suspect_camera = c;
  }
  if (result.suspect_camera >= 0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "camera %s's silhouette rejected %.1f%% of the hull: check its keying or calibration",
                  rig.cameras[result.suspect_camera].name.c_str(), 100.0 * result.cameras[result.suspect_camera].disagreement);
    result.warnings.push_back(buf);
  }

  if (result.occupied_voxels == 0) {
    result.status = CarveStatus::kEmptyHull;
    result.reason = "no voxel is inside every silhouette: the silhouettes are empty or do not agree (calibration?)";
  } else if (!result.touched_faces.empty()) {
    result.status = CarveStatus::kTouchesBoundary;
    std::string faces;
    for (const std::string& f : result.touched_faces) faces += (faces.empty() ? "" : ", ") + f;
    result.reason = "the hull reaches the capture volume's boundary (" + faces +
                    "): the performer may be partly outside the volume, or the background was keyed as foreground";
  }

  if (options.surface && result.occupied_voxels > 0) {
    const auto t1 = std::chrono::steady_clock::now();
    result.surface = ExtractSurface(result.occupancy);
    result.surface_voxels = std::int64_t(result.surface.size());
    result.surface_ms = MsSince(t1);
  }
  if (options.mesh && result.occupied_voxels > 0) {
    const auto t2 = std::chrono::steady_clock::now();
    result.mesh = MeshHull(result.occupancy, options.mesh_smoothing);
    const MeshMeasures measures = MeasureMesh(result.mesh);
    result.surface_area_m2 = measures.area_m2;
    result.mesh_volume_m3 = measures.volume_m3;
    result.mesh_ms = MsSince(t2);
  }
  return result;
}

}  // namespace hullcap
