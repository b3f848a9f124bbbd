// A 3D scene for reports, in plain types: meshes (hulls), bones (fitted skeletons), the camera rig.
// Rendered offscreen with VTK by scene_renderer.h; no VTK type appears here.
#pragma once

#include "rigs/rig.h"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace hullcap::report {

struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices;   // world metres
  std::vector<Eigen::Vector3i> triangles;
  Eigen::Vector3d colour{0.75, 0.78, 0.85};  // RGB 0..1
  double opacity = 1.0;
};

struct SceneBones {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bones;  // proximal, distal joint (world metres)
  Eigen::Vector3d colour{0.9, 0.2, 0.1};
  double radius = 0.012;  // metres
};

struct Scene {
  std::vector<SceneMesh> meshes;
  std::vector<SceneBones> skeletons;
  const Rig* rig = nullptr;        // cameras drawn as small frusta when set
  bool draw_floor = true;          // a grid on z = 0
};

// A view orbiting the capture volume's centre. Angles in degrees; azimuth 0 looks along +Y... see
// the implementation: the eye is at centre + distance * (cos(el) cos(az), cos(el) sin(az), sin(el)).
struct SceneView {
  std::string name = "front";
  double azimuth_deg = -90.0;
  double elevation_deg = 15.0;
  double distance = 5.0;  // metres
  Eigen::Vector3d centre{0.0, 0.0, 1.0};
};

// Standard report viewpoints: front, side, back, three-quarter from above.
std::vector<SceneView> StandardViews(const Eigen::Vector3d& centre, double distance);

}  // namespace hullcap::report
