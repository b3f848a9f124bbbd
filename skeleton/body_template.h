// The performer's personal body template (the paper's "movable 3D template"): the kinematic model in
// the scan pose, the scan's surface points segmented into body parts, an optional mesh, and where it
// came from. An immutable model: built once by the template builder (from a scan hull) or loaded from
// its file (template_io.h), then only read by tracking.
//
// Everything is in world coordinates of the scan (neutral) pose: the model's neutral pose is the scan
// pose, so a surface point p of segment i moves with SegmentMotion(model, world_from_joint, i) * p.
#pragma once

#include "skeleton/kinematic_model.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hullcap {

// Surface samples of the scan, each owned by one segment (joint index).
struct TemplateSurface {
  std::vector<Eigen::Vector3f> positions;  // world metres, scan pose
  std::vector<Eigen::Vector3f> normals;    // unit, outward
  std::vector<int> segment;                // joint index of the segment the point moves with
  int size() const { return int(positions.size()); }
};

// Optional closed surface mesh of the scan (for display and export); may be empty.
struct TemplateMesh {
  std::vector<Eigen::Vector3f> vertices;   // world metres, scan pose
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  std::vector<int> vertex_segment;         // joint index per vertex (empty or one per vertex)
  bool empty() const { return vertices.empty(); }
};

// Where the template came from.
struct TemplateProvenance {
  std::string scan_session;   // the scan session folder
  int scan_frame = -1;        // the frame the template was built from
  std::string builder;        // program and method that built it, e.g. "hullcap scan 0.1.0"
  std::string created;        // ISO 8601 time, UTC
  double voxel_size = 0.0;    // metres, of the scan hull (0 = unknown)
  std::string performer;      // free text
  std::string notes;          // free text, e.g. "ground-truth template from the simulator"
};

struct BodyTemplate {
  KinematicModel model;  // neutral pose = the scan pose
  TemplateSurface surface;
  TemplateMesh mesh;
  TemplateProvenance provenance;
  // Viewing direction and up of the performer in the scan (world, unit); informative, the joint
  // frames already encode them.
  Eigen::Vector3d forward = Eigen::Vector3d::UnitY();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();

  // Empty when consistent, else a sentence naming the field: sizes of the surface arrays agree, every
  // segment index is a joint, positions finite, normals unit (to 1e-3), mesh indices in range, and
  // every segment has at least one surface point.
  std::string Check() const;
  // Number of surface points per joint.
  std::vector<int> PointsPerSegment() const;
};

}  // namespace hullcap
