// Polygonises the zero level set of a sampled scalar field into one closed, consistently oriented
// triangle mesh ("marching cubes" with face-consistent disambiguation), and checks closed meshes.
//
// Each cube face's contour segments are decided from that face's four samples alone (an ambiguous
// face is resolved by the mean of its corners), so the two cubes sharing a face always agree:
// the surface has no cracks, every edge is shared by exactly two triangles, and every vertex has a
// single fan. Inside is value < 0; triangles are counter-clockwise seen from outside.
#pragma once

#include "sim/performer.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hullcap::sim {

struct SampledField {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // position of sample (0, 0, 0), metres
  double spacing = 0.01;                             // metres
  Eigen::Vector3i points = Eigen::Vector3i::Zero();  // samples per axis
  std::vector<float> value;                          // index i + points.x * (j + points.y * k)
};

// The level set as one mesh. When the field's zero set has several components only the largest
// (by triangle count) is kept; `components` (if given) receives how many there were.
TriangleMesh PolygoniseField(const SampledField& field, int* components = nullptr);

// Topology and volume of a triangle mesh.
struct MeshCheck {
  std::int64_t vertices = 0, triangles = 0, edges = 0;
  std::int64_t boundary_edges = 0;      // edges with one triangle
  std::int64_t nonmanifold_edges = 0;   // edges with more than two triangles
  std::int64_t misoriented_edges = 0;   // edges traversed twice in the same direction
  std::int64_t unused_vertices = 0;
  std::int64_t nonmanifold_vertices = 0;  // vertices whose triangles form more than one fan
  int components = 0;                     // connected by shared edges
  std::int64_t euler = 0;                 // V - E + F (2 for a closed genus-0 surface)
  double signed_volume = 0;               // cubic metres, > 0 for outward normals
  double area = 0;                        // square metres
  // Closed, two-manifold, consistently oriented, one component.
  bool Watertight() const {
    return triangles > 0 && boundary_edges == 0 && nonmanifold_edges == 0 && misoriented_edges == 0 &&
           nonmanifold_vertices == 0 && components == 1;
  }
};
MeshCheck CheckMesh(const TriangleMesh& mesh);

// Signed volume enclosed by a closed mesh (divergence theorem), cubic metres.
double SignedVolume(const TriangleMesh& mesh);

}  // namespace hullcap::sim
