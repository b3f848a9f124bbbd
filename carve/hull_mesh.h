// A watertight triangle mesh of a hull: flying edges (VTK's vtkFlyingEdges3D) over the occupancy,
// optionally smoothed, padded with empty voxels so the iso-surface always closes. VTK stays inside
// hull_mesh.cpp.
#pragma once

#include "carve/carve_result.h"

namespace hullcap {

// Iso-surface at 0.5 of the occupancy (1 inside, 0 outside, sampled at voxel centres) after
// `smoothing` passes of a separable [1 2 1]/4 filter (0..4; smoothing removes most of the voxel
// staircase, so the area is not overestimated). Triangles are oriented outwards. Empty occupancy
// gives an empty mesh.
HullMesh MeshHull(const OccupancyGrid& occupancy, int smoothing = 1);

}  // namespace hullcap
