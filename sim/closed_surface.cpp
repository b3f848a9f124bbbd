#include "sim/closed_surface.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <unordered_map>

namespace hullcap::sim {

namespace {

// Cube corners: index = x + 2y + 4z. Faces list their corners counter-clockwise seen from outside.
constexpr int kFace[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Unite(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

TriangleMesh PolygoniseField(const SampledField& f, int* components) {
  const int nx = f.points.x(), ny = f.points.y(), nz = f.points.z();
  auto at = [&](int i, int j, int k) -> std::int64_t { return i + std::int64_t(nx) * (j + std::int64_t(ny) * k); };
  // An exact zero counts as outside; a crossing always lies strictly inside an edge or at its end.
  auto inside = [&](std::int64_t p) { return f.value[p] < 0.0f; };

  // One vertex per sign-changing grid edge, numbered in grid order (deterministic).
  TriangleMesh mesh;
  std::array<std::vector<int>, 3> edge_vertex;
  for (auto& e : edge_vertex) e.assign(std::size_t(nx) * ny * nz, -1);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const std::int64_t p = at(i, j, k);
        const bool in = inside(p);
        const int step[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (int axis = 0; axis < 3; ++axis) {
          const int i2 = i + step[axis][0], j2 = j + step[axis][1], k2 = k + step[axis][2];
          if (i2 >= nx || j2 >= ny || k2 >= nz) continue;
          const std::int64_t q = at(i2, j2, k2);
          if (inside(q) == in) continue;
          const double a = f.value[p], b = f.value[q];
          const double t = a / (a - b);
          Eigen::Vector3d x = f.origin + f.spacing * Eigen::Vector3d(i, j, k);
          x[axis] += t * f.spacing;
          edge_vertex[axis][p] = int(mesh.vertices.size());
          mesh.vertices.push_back(x.cast<float>());
        }
      }

  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        std::int64_t corner[8];
        float v[8];
        int inside_count = 0;
        for (int c = 0; c < 8; ++c) {
          corner[c] = at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          v[c] = f.value[corner[c]];
          inside_count += v[c] < 0.0f;
        }
        if (inside_count == 0 || inside_count == 8) continue;
        // Vertex on the cube edge between corners c and d (they differ in one bit).
        auto edge_vid = [&](int c, int d) {
          const int base = std::min(c, d), bit = c ^ d;
          const int axis = bit == 1 ? 0 : (bit == 2 ? 1 : 2);
          return edge_vertex[axis][corner[base]];
        };
        // Directed contour segments on the faces, inside on the left seen from outside the cube.
        std::unordered_map<int, int> next;  // at most 12 entries
        next.reserve(16);
        std::unordered_map<int, int> vertex_faces;  // vertex -> bit mask of this cube's faces it lies on
        for (int fi = 0; fi < 6; ++fi) {
          const auto& face = kFace[fi];
          bool in[4];
          for (int m = 0; m < 4; ++m) in[m] = v[face[m]] < 0.0f;
          int leave[2], enter[2], nl = 0, ne = 0;
          for (int m = 0; m < 4; ++m) {
            const int m1 = (m + 1) & 3;
            if (in[m] && !in[m1]) leave[nl++] = m;
            if (!in[m] && in[m1]) enter[ne++] = m;
          }
          if (nl == 0) continue;
          auto vid = [&](int m) { return edge_vid(face[m], face[(m + 1) & 3]); };
          for (int m = 0; m < 4; ++m)
            if (in[m] != in[(m + 1) & 3]) vertex_faces[vid(m)] |= 1 << fi;
          if (nl == 1) {
            next[vid(leave[0])] = vid(enter[0]);
            continue;
          }
          // Ambiguous face: the two diagonals' sums are order-independent, so both cubes agree.
          const float centre = (v[face[0]] + v[face[2]]) + (v[face[1]] + v[face[3]]);
          const int shift = centre < 0.0f ? 1 : 3;  // inside connected across the face centre, or not
          for (int n = 0; n < 2; ++n) next[vid(leave[n])] = vid((leave[n] + shift) & 3);
        }
        // Each vertex starts one segment and ends another: the segments form disjoint loops.
        std::vector<int> loop;
        while (!next.empty()) {
          loop.clear();
          const int start = next.begin()->first;
          int cur = start;
          do {
            loop.push_back(cur);
            const auto it = next.find(cur);
            const int nxt = it->second;
            next.erase(it);
            cur = nxt;
          } while (cur != start);
          // The loop runs clockwise seen from outside the surface: fan it in reverse. A fan diagonal
          // between two vertices of one (ambiguous) face could be chosen by the neighbouring cube
          // as well, giving an edge with four triangles; start the fan where no diagonal joins two
          // vertices of a common face, or fan around a new centre vertex.
          const int n = int(loop.size());
          int fan_from = -1;
          for (int s = 0; s < n && fan_from < 0 && n > 3; ++s) {
            bool clean = true;
            for (int d = 2; d <= n - 2 && clean; ++d)
              clean = (vertex_faces[loop[s]] & vertex_faces[loop[(s + d) % n]]) == 0;
            if (clean) fan_from = s;
          }
          if (n == 3) fan_from = 0;
          if (fan_from >= 0) {
            for (int t = 1; t + 1 < n; ++t)
              mesh.triangles.emplace_back(loop[fan_from], loop[(fan_from + t + 1) % n], loop[(fan_from + t) % n]);
          } else {
            Eigen::Vector3f c = Eigen::Vector3f::Zero();
            for (int v : loop) c += mesh.vertices[v];
            const int centre = int(mesh.vertices.size());
            mesh.vertices.push_back(c / float(n));
            for (int t = 0; t < n; ++t) mesh.triangles.emplace_back(centre, loop[(t + 1) % n], loop[t]);
          }
        }
      }

  // Keep the largest connected component.
  const int nv = int(mesh.vertices.size());
  UnionFind uf(nv);
  for (const auto& t : mesh.triangles) {
    uf.Unite(t[0], t[1]);
    uf.Unite(t[0], t[2]);
  }
  std::unordered_map<int, std::int64_t> size;
  for (const auto& t : mesh.triangles) ++size[uf.Find(t[0])];
  if (components) *components = int(size.size());
  if (size.size() <= 1) return mesh;
  int best = -1;
  std::int64_t best_size = -1;
  for (const auto& [root, n] : size)
    if (n > best_size || (n == best_size && root < best)) best = root, best_size = n;
  TriangleMesh kept;
  std::vector<int> remap(nv, -1);
  for (int i = 0; i < nv; ++i)
    if (uf.Find(i) == best) {
      remap[i] = int(kept.vertices.size());
      kept.vertices.push_back(mesh.vertices[i]);
    }
  for (const auto& t : mesh.triangles)
    if (uf.Find(t[0]) == best) kept.triangles.emplace_back(remap[t[0]], remap[t[1]], remap[t[2]]);
  return kept;
}

double SignedVolume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

MeshCheck CheckMesh(const TriangleMesh& mesh) {
  MeshCheck r;
  r.vertices = std::int64_t(mesh.vertices.size());
  r.triangles = std::int64_t(mesh.triangles.size());
  const int nv = int(mesh.vertices.size());
  // Directed edge counts keyed by (from, to).
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(mesh.triangles.size() * 4);
  auto key = [](int a, int b) { return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b); };
  std::vector<int> used(nv, 0);
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      ++directed[key(t[e], t[(e + 1) % 3])];
      used[t[e]] = 1;
    }
  for (const auto& [k, n] : directed) {
    const int a = int(k >> 32), b = int(k & 0xffffffffu);
    if (n > 1) r.misoriented_edges += 1;
    const auto rev = directed.find(key(b, a));
    const int m = rev == directed.end() ? 0 : rev->second;
    if (a < b || m == 0) {
      ++r.edges;
      const int total = n + m;
      if (total == 1) ++r.boundary_edges;
      if (total > 2) ++r.nonmanifold_edges;
    }
  }
  for (int u : used) r.unused_vertices += u == 0;
  // Vertex fans: the triangles around a vertex, linked through shared edges, must form one cycle.
  std::vector<std::vector<int>> around(nv);
  for (int ti = 0; ti < int(mesh.triangles.size()); ++ti)
    for (int e = 0; e < 3; ++e) around[mesh.triangles[ti][e]].push_back(ti);
  for (int vi = 0; vi < nv; ++vi) {
    const auto& tris = around[vi];
    if (tris.empty()) continue;
    // Union triangles of this vertex that share an edge through the vertex.
    std::unordered_map<int, int> first_with;  // other vertex -> local triangle index
    UnionFind local(int(tris.size()));
    for (int li = 0; li < int(tris.size()); ++li) {
      const auto& t = mesh.triangles[tris[li]];
      for (int e = 0; e < 3; ++e) {
        if (t[e] == vi) continue;
        const auto [it, fresh] = first_with.emplace(t[e], li);
        if (!fresh) local.Unite(li, it->second);
      }
    }
    int roots = 0;
    for (int li = 0; li < int(tris.size()); ++li) roots += local.Find(li) == li;
    if (roots > 1) ++r.nonmanifold_vertices;
  }
  UnionFind uf(nv);
  for (const auto& t : mesh.triangles) {
    uf.Unite(t[0], t[1]);
    uf.Unite(t[0], t[2]);
  }
  for (int vi = 0; vi < nv; ++vi) r.components += used[vi] && uf.Find(vi) == vi;
  r.euler = (r.vertices - r.unused_vertices) - r.edges + r.triangles;
  r.signed_volume = SignedVolume(mesh);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    r.area += 0.5 * (b - a).cross(c - a).norm();
  }
  return r;
}

}  // namespace hullcap::sim
