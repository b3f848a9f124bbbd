// What carving one frameset produces: the occupancy, the surface as points with outward normals,
// a watertight mesh, and the figures (volume, area, bounding box, per-camera agreement, status).
// Plain types only, so downstream stages (template builder, ICP) need no PCL, VTK or OpenMesh.
#pragma once

#include "session/occupancy_io.h"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

// Surface voxels of a hull: each point lies half a voxel out from an occupied surface voxel's
// centre along its outward unit normal (so on the iso-surface between occupied and empty voxels).
struct SurfaceCloud {
  std::vector<Eigen::Vector3f> points;   // world metres
  std::vector<Eigen::Vector3f> normals;  // unit, pointing out of the body
  std::size_t size() const { return points.size(); }
};

// A closed triangle mesh; triangles are counter-clockwise seen from outside (outward normals).
struct HullMesh {
  std::vector<Eigen::Vector3f> vertices;   // world metres
  std::vector<Eigen::Vector3i> triangles;  // vertex indices
  bool empty() const { return triangles.empty(); }
};

// How one camera's silhouette agreed with the final hull.
struct CameraAgreement {
  std::string camera;
  bool used = false;                // a silhouette was given for this frame (else the camera is unknown)
  std::int64_t votes_against = 0;   // voxels of the final hull whose centre this camera put on background
  double disagreement = 0;          // votes_against / hull voxels (0 when the hull is empty)
};

enum class CarveStatus {
  kOk,
  kEmptyHull,             // no voxel survived
  kTouchesBoundary,       // the hull reaches a face of the capture volume: the performer may be cut off
  kTooFewSilhouettes,     // fewer usable silhouettes than min_views
};
const char* ToString(CarveStatus status);  // "ok", "empty_hull", "touches_boundary", "too_few_silhouettes"

struct CarveResult {
  CarveStatus status = CarveStatus::kOk;
  std::string reason;                 // a sentence when status != kOk
  std::vector<std::string> warnings;  // e.g. a suspect camera, a camera without a silhouette

  OccupancyGrid occupancy;  // on VoxelGrid::Over(capture volume, voxel size)
  SurfaceCloud surface;     // empty unless options.surface
  HullMesh mesh;            // empty unless options.mesh

  std::int64_t occupied_voxels = 0;
  std::int64_t surface_voxels = 0;
  double volume_m3 = 0;          // occupied voxels x voxel volume
  double mesh_volume_m3 = 0;     // enclosed by the mesh (divergence theorem); 0 without a mesh
  double surface_area_m2 = 0;    // of the mesh; 0 without a mesh
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();  // of the occupied voxels (cube faces), world metres
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  std::vector<std::string> touched_faces;  // "-x", "+x", "-y", "+y", "-z", "+z" the hull reaches

  std::vector<CameraAgreement> cameras;  // rig order
  int cameras_used = 0;
  int suspect_camera = -1;  // rig index of the camera that disagreed most, when above suspect_fraction

  double carve_ms = 0, surface_ms = 0, mesh_ms = 0;  // wall-clock timings, milliseconds

  bool flagged() const { return status != CarveStatus::kOk; }
  // One line: status, voxels, volume, area, cameras, suspect, timings.
  std::string Summary() const;
};

}  // namespace hullcap
