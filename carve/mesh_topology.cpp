#include "carve/mesh_topology.h"

#include <algorithm>
#include <numeric>
#include <vector>

namespace hullcap {

namespace {
int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}
}  // namespace

MeshMeasures MeasureMesh(const HullMesh& mesh) {
  double volume6 = 0, area2 = 0;
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    const Eigen::Vector3d p0 = mesh.vertices[tri[0]].cast<double>(), p1 = mesh.vertices[tri[1]].cast<double>(),
                          p2 = mesh.vertices[tri[2]].cast<double>();
    volume6 += p0.dot(p1.cross(p2));
    area2 += (p1 - p0).cross(p2 - p0).norm();
  }
  MeshMeasures m;
  m.area_m2 = 0.5 * area2;
  m.volume_m3 = volume6 / 6.0;
  return m;
}

MeshTopology AnalyseMesh(const HullMesh& mesh) {
  MeshTopology t;
  t.vertices = std::int64_t(mesh.vertices.size());
  t.triangles = std::int64_t(mesh.triangles.size());
  // Directed half-edges grouped by their undirected edge: bucketed by the lower vertex (a counting
  // sort, linear in the mesh), then ordered by the higher one within the bucket (a few entries).
  struct HalfEdge {
    std::uint32_t high;  // max(a, b)
    bool forward;        // a < b
    int triangle;
  };
  const std::size_t nv = mesh.vertices.size();
  std::vector<std::uint32_t> start(nv + 1, 0);
  std::vector<char> used(nv, 0);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Eigen::Vector3i& tri = mesh.triangles[f];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) ++t.degenerate_triangles;
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = std::uint32_t(tri[e]), b = std::uint32_t(tri[(e + 1) % 3]);
      used[a] = used[b] = 1;
      ++start[std::min(a, b) + 1];
    }
  }
  const MeshMeasures measures = MeasureMesh(mesh);
  t.area_m2 = measures.area_m2;
  t.volume_m3 = measures.volume_m3;
  t.unused_vertices = std::count(used.begin(), used.end(), 0);
  for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  std::vector<HalfEdge> half(mesh.triangles.size() * 3);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
      for (int e = 0; e < 3; ++e) {
        const std::uint32_t a = std::uint32_t(mesh.triangles[f][e]), b = std::uint32_t(mesh.triangles[f][(e + 1) % 3]);
        half[fill[std::min(a, b)]++] = {std::max(a, b), a < b, int(f)};
      }
  }
  std::vector<int> parent(mesh.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t v = 0; v < nv; ++v) {
    HalfEdge* b0 = half.data() + start[v];
    HalfEdge* b1 = half.data() + start[v + 1];
    auto by_high = [](const HalfEdge& a, const HalfEdge& b) { return a.high < b.high; };
    if (b1 - b0 > 32) {
      std::sort(b0, b1, by_high);  // a fan (any mesh may have one)
    } else {
      for (HalfEdge* x = b0 + 1; x < b1; ++x)  // insertion sort: a hull's vertex has a few edges
        for (HalfEdge* y = x; y > b0 && by_high(*y, *(y - 1)); --y) std::swap(*(y - 1), *y);
    }
    for (HalfEdge* i = b0; i < b1;) {
      HalfEdge* j = i;
      int forward = 0;
      while (j < b1 && j->high == i->high) {
        forward += j->forward;
        const int a = Find(parent, i->triangle), b = Find(parent, j->triangle);
        if (a != b) parent[a] = b;
        ++j;
      }
      const std::ptrdiff_t uses = j - i;
      ++t.edges;
      if (uses == 1) ++t.boundary_edges;
      else if (uses > 2) ++t.non_manifold_edges;
      else if (forward != 1) ++t.misoriented_edges;
      i = j;
    }
  }
  for (std::size_t f = 0; f < parent.size(); ++f) t.components += Find(parent, int(f)) == int(f);
  t.euler_characteristic = int(t.vertices - t.unused_vertices - t.edges + t.triangles);
  return t;
}

}  // namespace hullcap
