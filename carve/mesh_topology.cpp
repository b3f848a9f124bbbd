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

MeshTopology AnalyseMesh(const HullMesh& mesh) {
  MeshTopology t;
  t.vertices = std::int64_t(mesh.vertices.size());
  t.triangles = std::int64_t(mesh.triangles.size());
  // Directed half-edges (a, b) packed into 64 bits; sorted by undirected key to count uses.
  struct HalfEdge {
    std::uint64_t key;  // min << 32 | max
    bool forward;       // a < b
    int triangle;
  };
  std::vector<HalfEdge> half;
  half.reserve(mesh.triangles.size() * 3);
  std::vector<char> used(mesh.vertices.size(), 0);
  double volume6 = 0, area2 = 0;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const Eigen::Vector3i& tri = mesh.triangles[f];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) ++t.degenerate_triangles;
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = std::uint32_t(tri[e]), b = std::uint32_t(tri[(e + 1) % 3]);
      used[a] = used[b] = 1;
      half.push_back({(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b), a < b, int(f)});
    }
    const Eigen::Vector3d p0 = mesh.vertices[tri[0]].cast<double>(), p1 = mesh.vertices[tri[1]].cast<double>(),
                          p2 = mesh.vertices[tri[2]].cast<double>();
    volume6 += p0.dot(p1.cross(p2));
    area2 += (p1 - p0).cross(p2 - p0).norm();
  }
  t.area_m2 = 0.5 * area2;
  t.volume_m3 = volume6 / 6.0;
  t.unused_vertices = std::count(used.begin(), used.end(), 0);
  std::sort(half.begin(), half.end(), [](const HalfEdge& a, const HalfEdge& b) { return a.key < b.key; });
  std::vector<int> parent(mesh.triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    int forward = 0;
    while (j < half.size() && half[j].key == half[i].key) {
      forward += half[j].forward;
      const int a = Find(parent, half[i].triangle), b = Find(parent, half[j].triangle);
      if (a != b) parent[a] = b;
      ++j;
    }
    const std::size_t uses = j - i;
    ++t.edges;
    if (uses == 1) ++t.boundary_edges;
    else if (uses > 2) ++t.non_manifold_edges;
    else if (forward != 1) ++t.misoriented_edges;
    i = j;
  }
  for (std::size_t f = 0; f < parent.size(); ++f) t.components += Find(parent, int(f)) == int(f);
  t.euler_characteristic = int(t.vertices - t.unused_vertices - t.edges + t.triangles);
  return t;
}

}  // namespace hullcap
