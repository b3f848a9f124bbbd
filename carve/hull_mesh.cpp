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

// One [1 2 1]/4 pass along one axis of a dense float volume (x fastest); outside counts as 0. Each
// output line is computed from whole input lines (along y and z the neighbours are the lines
// before and after, along x the samples either side), so the inner loops run over contiguous
// memory; every sample is 0.25 * left + 0.5 * centre + 0.25 * right, in that order.
void SmoothAxis(std::vector<float>& v, const Eigen::Vector3i& n, int axis) {
  const std::int64_t nx = n.x(), plane = nx * n.y();
  std::vector<float> out(v.size());
  tbb::parallel_for(0, n.z(), [&](int k) {
    for (int j = 0; j < n.y(); ++j) {
      const std::int64_t row = nx * j + plane * k;
      const float* c = v.data() + row;
      float* o = out.data() + row;
      if (axis == 0) {
        if (nx == 1) {
          o[0] = 0.25f * 0.0f + 0.5f * c[0] + 0.25f * 0.0f;
          continue;
        }
        o[0] = 0.25f * 0.0f + 0.5f * c[0] + 0.25f * c[1];
        for (std::int64_t i = 1; i + 1 < nx; ++i) o[i] = 0.25f * c[i - 1] + 0.5f * c[i] + 0.25f * c[i + 1];
        o[nx - 1] = 0.25f * c[nx - 2] + 0.5f * c[nx - 1] + 0.25f * 0.0f;
        continue;
      }
      const std::int64_t st = axis == 1 ? nx : plane;
      const int at = axis == 1 ? j : k, len = axis == 1 ? n.y() : n.z();
      const float* l = at > 0 ? c - st : nullptr;
      const float* r = at + 1 < len ? c + st : nullptr;
      if (l && r) {
        for (std::int64_t i = 0; i < nx; ++i) o[i] = 0.25f * l[i] + 0.5f * c[i] + 0.25f * r[i];
      } else {
        for (std::int64_t i = 0; i < nx; ++i)
          o[i] = 0.25f * (l ? l[i] : 0.0f) + 0.5f * c[i] + 0.25f * (r ? r[i] : 0.0f);
      }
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
  // Row by row over the part of the sub-volume inside the grid (the padding outside stays 0).
  const int i0 = std::max(0, -start.x()), i1 = std::min(n.x(), g.dims.x() - start.x());
  for (int k = 0; k < n.z(); ++k) {
    const int gk = start.z() + k;
    if (gk < 0 || gk >= g.dims.z()) continue;
    for (int j = 0; j < n.y(); ++j) {
      const int gj = start.y() + j;
      if (gj < 0 || gj >= g.dims.y()) continue;
      if (i1 <= i0) continue;
      const auto* src = occupancy.occupied.data() + g.Index(start.x() + i0, gj, gk);
      float* dst = field.data() + std::size_t(n.x()) * (j + std::size_t(n.y()) * k) + i0;
      for (int i = 0; i < i1 - i0; ++i) dst[i] = src[i] ? 1.0f : 0.0f;
    }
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
