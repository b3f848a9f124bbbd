// Topology and figures of a triangle mesh: is it watertight and consistently oriented, its area
// and enclosed volume. Plain code (no mesh library), so tests can check any mesh independently.
#pragma once

#include "carve/carve_result.h"

#include <cstdint>

namespace hullcap {

struct MeshTopology {
  std::int64_t vertices = 0, triangles = 0, edges = 0;
  std::int64_t boundary_edges = 0;       // used by one triangle
  std::int64_t non_manifold_edges = 0;   // used by more than two triangles
  std::int64_t misoriented_edges = 0;    // used twice in the same direction (inconsistent winding)
  std::int64_t degenerate_triangles = 0; // repeated vertex index
  std::int64_t unused_vertices = 0;
  int components = 0;                    // connected by shared edges
  int euler_characteristic = 0;          // V - E + F (2 per sphere-like closed component)
  double area_m2 = 0;
  double volume_m3 = 0;                  // signed: positive when the triangles face outwards
  bool watertight() const { return triangles > 0 && boundary_edges == 0 && non_manifold_edges == 0 && misoriented_edges == 0; }
};

MeshTopology AnalyseMesh(const HullMesh& mesh);

// The area and the enclosed volume alone, the sums AnalyseMesh reports: for a caller that needs
// only these (the carver's figures of every frame), without the edge and component analysis.
struct MeshMeasures {
  double area_m2 = 0;
  double volume_m3 = 0;  // signed, as MeshTopology's
};
MeshMeasures MeasureMesh(const HullMesh& mesh);

}  // namespace hullcap
