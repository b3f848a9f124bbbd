#include "sim/occupancy.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hullcap::sim {

namespace {

// Orientation of p against the directed edge a->b in the (y, z) plane, evaluated in one canonical
// order of the edge's endpoints so that the two triangles sharing an edge get exactly opposite
// values: a ray passing exactly through an edge is counted by exactly one of them.
struct P2 {
  double y, z;
};
inline bool Less(const P2& a, const P2& b) { return a.y < b.y || (a.y == b.y && a.z < b.z); }
inline double Orient(const P2& a, const P2& b, const P2& p) {
  if (Less(b, a)) return -((a.y - b.y) * (p.z - b.z) - (a.z - b.z) * (p.y - b.y));
  return (b.y - a.y) * (p.z - a.z) - (b.z - a.z) * (p.y - a.y);
}
// Tie rule for a point exactly on an edge (Orient == 0): symbolic perturbation of the point by
// (+eps, +eps^2) in (y, z), decided from the edge direction alone.
inline bool OwnsTie(const P2& a, const P2& b) {
  // Orient(a, b, p + (eps, eps^2)) = (b.y - a.y) eps^2 - (b.z - a.z) eps: sign of -(dz), else of dy.
  const double dz = b.z - a.z, dy = b.y - a.y;
  return dz != 0 ? -dz > 0 : dy > 0;
}
inline bool Inside(const P2& a, const P2& b, const P2& p) {
  const double o = Orient(a, b, p);
  if (o != 0) return o > 0;
  // Consistent with the canonical evaluation: decide in canonical order, then flip.
  return Less(b, a) ? !OwnsTie(b, a) : OwnsTie(a, b);
}

}  // namespace

std::vector<std::uint8_t> TrueOccupancy(const TriangleMesh& mesh, const VoxelGrid& grid) {
  const int nx = grid.dims.x(), ny = grid.dims.y(), nz = grid.dims.z();
  std::vector<std::uint8_t> occ(std::size_t(grid.Count()), 0);
  if (mesh.triangles.empty() || grid.Count() == 0) return occ;
  const double s = grid.voxel_size;
  // Bucket triangles by the voxel-centre planes z_k their (y, z) footprint spans.
  std::vector<std::vector<int>> by_k(nz);
  for (int ti = 0; ti < int(mesh.triangles.size()); ++ti) {
    const auto& t = mesh.triangles[ti];
    double zlo = 1e30, zhi = -1e30;
    for (int e = 0; e < 3; ++e) zlo = std::min(zlo, double(mesh.vertices[t[e]].z())), zhi = std::max(zhi, double(mesh.vertices[t[e]].z()));
    const int k0 = std::max(0, int(std::floor((zlo - grid.origin.z()) / s - 0.5)));
    const int k1 = std::min(nz - 1, int(std::ceil((zhi - grid.origin.z()) / s - 0.5)));
    for (int k = k0; k <= k1; ++k) by_k[k].push_back(ti);
  }
  // Along each row of voxel centres (a ray in +x), signed crossings give the winding number:
  // +1 entering through an outward-facing triangle, -1 leaving. A voxel is inside when the winding
  // number at its centre is positive, which also counts overlaps of a self-intersecting skin once.
  tbb::parallel_for(0, nz, [&](int k) {
    const double zc = grid.origin.z() + (k + 0.5) * s;
    std::vector<std::vector<std::pair<double, int>>> rows(ny);
    for (int ti : by_k[k]) {
      const auto& t = mesh.triangles[ti];
      const Eigen::Vector3d A = mesh.vertices[t[0]].cast<double>(), B = mesh.vertices[t[1]].cast<double>(),
                            C = mesh.vertices[t[2]].cast<double>();
      const P2 a{A.y(), A.z()}, b{B.y(), B.z()}, c{C.y(), C.z()};
      const double area = Orient(a, b, c);
      if (area == 0) continue;  // parallel to the rays: never crossed transversally
      const double ylo = std::min({a.y, b.y, c.y}), yhi = std::max({a.y, b.y, c.y});
      const int j0 = std::max(0, int(std::floor((ylo - grid.origin.y()) / s - 0.5)));
      const int j1 = std::min(ny - 1, int(std::ceil((yhi - grid.origin.y()) / s - 0.5)));
      // Projected counter-clockwise in (y, z) means the normal has n.x > 0: leaving the body.
      const int sign = area > 0 ? -1 : 1;
      for (int j = j0; j <= j1; ++j) {
        const P2 p{grid.origin.y() + (j + 0.5) * s, zc};
        bool in;
        if (area > 0) in = Inside(a, b, p) && Inside(b, c, p) && Inside(c, a, p);
        else in = Inside(a, c, p) && Inside(c, b, p) && Inside(b, a, p);
        if (!in) continue;
        // x of the triangle's plane at (y, z).
        const Eigen::Vector3d n = (B - A).cross(C - A);
        const double x = A.x() - (n.y() * (p.y - A.y()) + n.z() * (p.z - A.z())) / n.x();
        rows[j].emplace_back(x, sign);
      }
    }
    for (int j = 0; j < ny; ++j) {
      auto& r = rows[j];
      if (r.empty()) continue;
      std::sort(r.begin(), r.end());
      int winding = 0;
      std::size_t next = 0;
      std::uint8_t* out = &occ[std::size_t(grid.Index(0, j, k))];
      for (int i = 0; i < nx; ++i) {
        const double xc = grid.origin.x() + (i + 0.5) * s;
        while (next < r.size() && r[next].first < xc) winding += r[next++].second;
        out[i] = winding > 0;
      }
    }
  });
  return occ;
}

}  // namespace hullcap::sim
