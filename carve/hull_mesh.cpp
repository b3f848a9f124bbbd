// The only file of the carve module that includes VTK.
#include "carve/hull_mesh.h"

#include <vtkCellArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

namespace hullcap {

namespace {

// One [1 2 1]/4 pass along one axis of a dense float volume (x fastest); outside counts as 0.
void SmoothAxis(std::vector<float>& v, const Eigen::Vector3i& n, int axis) {
  const std::int64_t stride[3] = {1, n.x(), std::int64_t(n.x()) * n.y()};
  const int len = n[axis];
  const std::int64_t st = stride[axis];
  std::vector<float> out(v.size());
  tbb::parallel_for(0, n.z(), [&](int k) {
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const int idx3[3] = {i, j, k};
        const std::int64_t p = i + stride[1] * j + stride[2] * k;
        const float left = idx3[axis] > 0 ? v[p - st] : 0.0f;
        const float right = idx3[axis] + 1 < len ? v[p + st] : 0.0f;
        out[p] = 0.25f * left + 0.5f * v[p] + 0.25f * right;
      }
  });
  v.swap(out);
}

}  // namespace

HullMesh MeshHull(const OccupancyGrid& occupancy, int smoothing) {
  HullMesh mesh;
  const VoxelGrid& g = occupancy.grid;
  Eigen::Vector3i lo, hi;
  if (!occupancy.OccupiedBounds(&lo, &hi)) return mesh;
  smoothing = std::clamp(smoothing, 0, 4);
  // Sub-volume around the hull, padded so the smoothed field is 0 on its border (closed surface).
  const int pad = smoothing + 2;
  const Eigen::Vector3i start = lo.array() - pad;
  const Eigen::Vector3i n = (hi - lo).array() + 1 + 2 * pad;
  std::vector<float> field(std::size_t(n.x()) * n.y() * n.z(), 0.0f);
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) {
        const int gi = start.x() + i, gj = start.y() + j, gk = start.z() + k;
        if (g.Contains(gi, gj, gk) && occupancy.occupied[g.Index(gi, gj, gk)])
          field[i + std::size_t(n.x()) * (j + std::size_t(n.y()) * k)] = 1.0f;
      }
  for (int pass = 0; pass < smoothing; ++pass)
    for (int axis = 0; axis < 3; ++axis) SmoothAxis(field, n, axis);

  vtkNew<vtkImageData> image;
  image->SetDimensions(n.x(), n.y(), n.z());
  image->SetSpacing(g.voxel_size, g.voxel_size, g.voxel_size);
  const Eigen::Vector3d origin = g.Centre(start.x(), start.y(), start.z());  // samples sit at voxel centres
  image->SetOrigin(origin.x(), origin.y(), origin.z());
  image->AllocateScalars(VTK_FLOAT, 1);
  std::copy(field.begin(), field.end(), static_cast<float*>(image->GetScalarPointer()));

  vtkNew<vtkFlyingEdges3D> edges;
  edges->SetInputData(image);
  // Slightly off 0.5 so no smoothed sample lies exactly on the iso-value (that makes zero-length edges).
  edges->SetValue(0, 0.4999);
  edges->ComputeNormalsOff();
  edges->ComputeGradientsOff();
  edges->ComputeScalarsOff();
  edges->InterpolateAttributesOff();
  edges->Update();
  vtkPolyData* poly = edges->GetOutput();
  vtkPoints* points = poly->GetPoints();
  if (!points) return mesh;
  mesh.vertices.resize(std::size_t(points->GetNumberOfPoints()));
  for (vtkIdType p = 0; p < points->GetNumberOfPoints(); ++p) {
    double x[3];
    points->GetPoint(p, x);
    mesh.vertices[std::size_t(p)] = Eigen::Vector3f(float(x[0]), float(x[1]), float(x[2]));
  }
  vtkCellArray* polys = poly->GetPolys();
  mesh.triangles.reserve(std::size_t(polys->GetNumberOfCells()));
  polys->InitTraversal();
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  while (polys->GetNextCell(npts, pts))
    if (npts == 3) mesh.triangles.emplace_back(int(pts[0]), int(pts[1]), int(pts[2]));
  // Orient outwards: the signed enclosed volume must be positive.
  double volume6 = 0;
  for (const Eigen::Vector3i& t : mesh.triangles)
    volume6 += double(mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])));
  if (volume6 < 0)
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

}  // namespace hullcap
