// The only file of the export code that includes OpenMesh.
#include "studio_app/export/avatar_mesh.h"

#include "carve/hull_mesh.h"
#include "carve/mesh_topology.h"
#include "common/input_error.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <map>
#include <array>
#include <unordered_map>

namespace hullcap::exporting {

std::string AvatarMeshOptions::Check() const {
  if (target_triangles != 0 && target_triangles < 100) return "target_triangles must be 0 (keep all) or at least 100";
  if (!(voxel_size >= 0.002 && voxel_size <= 0.1)) return "voxel_size must be between 0.002 and 0.1 m";
  if (seal_voxels < 0 || seal_voxels > 4) return "seal_voxels must be between 0 and 4";
  if (!(max_normal_deviation_deg >= 10 && max_normal_deviation_deg <= 180))
    return "max_normal_deviation_deg must be between 10 and 180";
  return "";
}

std::string AvatarMesh::Summary() const {
  char b[256];
  if (max_normal_deviation_used_deg > 0)
    std::snprintf(b, sizeof b, "avatar: %s, %d triangles decimated to %zu (normal limit %.0f deg)", source.c_str(),
                  input_triangles, triangles.size(), max_normal_deviation_used_deg);
  else
    std::snprintf(b, sizeof b, "avatar: %s, %zu triangles", source.c_str(), triangles.size());
  std::string s = b;
  if (welded_vertices > 0) s += ", " + std::to_string(welded_vertices) + " coincident vertices merged";
  if (relabelled_vertices > 0) s += ", " + std::to_string(relabelled_vertices) + " vertices of stray segment patches relabelled";
  return s + (watertight ? ", closed" : ", open");
}

namespace {

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

bool Watertight(const std::vector<Eigen::Vector3f>& v, const std::vector<Eigen::Vector3i>& t) {
  HullMesh m;
  m.vertices = v;
  m.triangles = t;
  return AnalyseMesh(m).watertight();
}

// Nearest surface point by a uniform grid of buckets.
class PointGrid {
 public:
  PointGrid(const std::vector<Eigen::Vector3f>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[Key(Cell(points[i]))].push_back(int(i));
  }
  int Nearest(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = Cell(p);
    int best = -1;
    double best_d = std::numeric_limits<double>::max();
    for (int r = 0; r < 64; ++r) {
      for (int i = -r; i <= r; ++i)
        for (int j = -r; j <= r; ++j)
          for (int k = -r; k <= r; ++k) {
            if (std::max({std::abs(i), std::abs(j), std::abs(k)}) != r) continue;  // the shell of ring r
            auto it = cells_.find(Key(c + Eigen::Vector3i(i, j, k)));
            if (it == cells_.end()) continue;
            for (int q : it->second) {
              const double d = (points_[std::size_t(q)] - p).squaredNorm();
              if (d < best_d) best_d = d, best = q;
            }
          }
      // Every point beyond ring r is farther than r cells.
      if (best >= 0 && std::sqrt(best_d) <= r * cell_) break;
    }
    return best;
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3f& p) const {
    return Eigen::Vector3i(int(std::floor(p.x() / cell_)), int(std::floor(p.y() / cell_)), int(std::floor(p.z() / cell_)));
  }
  static std::int64_t Key(const Eigen::Vector3i& c) {
    return (std::int64_t(c.x() + 100000) * 200003 + (c.y() + 100000)) * 200003 + (c.z() + 100000);
  }
  const std::vector<Eigen::Vector3f>& points_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

// A closed surface around the surface points: their voxels (dilated to seal gaps), filled inside
// (everything the outside cannot reach), eroded back, meshed.
HullMesh RebuildSurface(const TemplateSurface& s, const AvatarMeshOptions& o) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (const Eigen::Vector3f& p : s.positions) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  const int pad = o.seal_voxels + 3;
  OccupancyGrid occ;
  VoxelGrid& g = occ.grid;
  g.voxel_size = o.voxel_size;
  g.origin = lo - Eigen::Vector3d::Constant(pad * o.voxel_size);
  const Eigen::Vector3d n = (hi - lo) / o.voxel_size;
  g.dims = Eigen::Vector3i(int(std::ceil(n.x())) + 2 * pad, int(std::ceil(n.y())) + 2 * pad, int(std::ceil(n.z())) + 2 * pad);
  const std::int64_t count = g.Count();
  std::vector<std::uint8_t> shell(std::size_t(count), 0);
  auto mark = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = (p - g.origin) / o.voxel_size;
    const int i = int(std::floor(q.x())), j = int(std::floor(q.y())), k = int(std::floor(q.z()));
    if (g.Contains(i, j, k)) shell[std::size_t(g.Index(i, j, k))] = 1;
  };
  for (int i = 0; i < s.size(); ++i) {
    // The points lie on the surface: mark their voxel and the one half a voxel in.
    mark(s.positions[std::size_t(i)].cast<double>());
    mark(s.positions[std::size_t(i)].cast<double>() - 0.5 * o.voxel_size * s.normals[std::size_t(i)].cast<double>());
  }
  const int dx = 1, dy = g.dims.x(), dz = g.dims.x() * g.dims.y();
  const int step[6] = {dx, -dx, dy, -dy, dz, -dz};
  auto neighbours_ok = [&](std::int64_t idx, int s_k) {
    const int i = int(idx % g.dims.x()), j = int((idx / g.dims.x()) % g.dims.y()), k = int(idx / dz);
    switch (s_k) {
      case 0: return i + 1 < g.dims.x();
      case 1: return i > 0;
      case 2: return j + 1 < g.dims.y();
      case 3: return j > 0;
      case 4: return k + 1 < g.dims.z();
      default: return k > 0;
    }
  };
  auto grow = [&](std::vector<std::uint8_t>& m, std::uint8_t value) {
    std::vector<std::uint8_t> next = m;
    for (std::int64_t idx = 0; idx < count; ++idx)
      if (m[std::size_t(idx)] == value)
        for (int s_k = 0; s_k < 6; ++s_k)
          if (neighbours_ok(idx, s_k)) next[std::size_t(idx + step[s_k])] = value;
    m.swap(next);
  };
  for (int r = 0; r < o.seal_voxels; ++r) grow(shell, 1);
  // Outside: flood from a corner through voxels that are not shell.
  std::vector<std::uint8_t> outside(std::size_t(count), 0);
  std::deque<std::int64_t> queue{0};
  outside[0] = 1;
  while (!queue.empty()) {
    const std::int64_t idx = queue.front();
    queue.pop_front();
    for (int s_k = 0; s_k < 6; ++s_k) {
      if (!neighbours_ok(idx, s_k)) continue;
      const std::int64_t m = idx + step[s_k];
      if (!outside[std::size_t(m)] && !shell[std::size_t(m)]) {
        outside[std::size_t(m)] = 1;
        queue.push_back(m);
      }
    }
  }
  for (int r = 0; r < o.seal_voxels; ++r) grow(outside, 1);  // erode the solid back by the sealing
  occ.occupied.resize(std::size_t(count));
  for (std::int64_t idx = 0; idx < count; ++idx) occ.occupied[std::size_t(idx)] = outside[std::size_t(idx)] ? 0 : 1;
  return MeshHull(occ, 1);
}

// Vertices at exactly the same position merged (the first keeps its segment) and the triangles
// that lose a corner dropped. An iso-surface whose field equals the iso value at a sample point
// (a smoothed occupancy hits 0.5 exactly) has such twins and zero-area triangles between them,
// which no collapse can remove (their normals are undefined). Returns false, leaving the mesh as
// it was, when merging would break a closed surface (two sheets touching at a point).
bool WeldCoincidentVertices(AvatarMesh* m, int* welded) {
  std::map<std::array<float, 3>, int> first;
  std::vector<int> to(m->vertices.size());
  AvatarMesh w;
  for (std::size_t i = 0; i < m->vertices.size(); ++i) {
    const Eigen::Vector3f& v = m->vertices[i];
    auto [it, added] = first.emplace(std::array<float, 3>{v.x(), v.y(), v.z()}, int(w.vertices.size()));
    if (added) {
      w.vertices.push_back(v);
      if (!m->segment.empty()) w.segment.push_back(m->segment[i]);
    }
    to[i] = it->second;
  }
  *welded = int(m->vertices.size() - w.vertices.size());
  if (*welded == 0) return true;
  for (const Eigen::Vector3i& t : m->triangles) {
    const Eigen::Vector3i u(to[std::size_t(t[0])], to[std::size_t(t[1])], to[std::size_t(t[2])]);
    if (u[0] != u[1] && u[1] != u[2] && u[0] != u[2]) w.triangles.push_back(u);
  }
  if (Watertight(m->vertices, m->triangles) && !Watertight(w.vertices, w.triangles)) {
    *welded = 0;
    return false;
  }
  m->vertices.swap(w.vertices);
  m->triangles.swap(w.triangles);
  m->segment.swap(w.segment);
  return true;
}

}  // namespace

AvatarMesh DecimateAvatarMesh(const AvatarMesh& in, const AvatarMeshOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("avatar mesh: " + err);
  AvatarMesh out = in;
  out.input_triangles = int(in.triangles.size());
  out.input_watertight = Watertight(in.vertices, in.triangles);
  WeldCoincidentVertices(&out, &out.welded_vertices);
  if (options.target_triangles == 0 || int(out.triangles.size()) <= options.target_triangles) {
    out.watertight = Watertight(out.vertices, out.triangles);
    return out;
  }
  const AvatarMesh welded = out;
  TriMesh tm;
  OpenMesh::VPropHandleT<int> seg;
  tm.add_property(seg);
  std::vector<TriMesh::VertexHandle> vh;
  for (std::size_t i = 0; i < welded.vertices.size(); ++i) {
    const Eigen::Vector3f& v = welded.vertices[i];
    vh.push_back(tm.add_vertex(TriMesh::Point(v.x(), v.y(), v.z())));
    tm.property(seg, vh.back()) = welded.segment.empty() ? 0 : welded.segment[i];
  }
  for (const Eigen::Vector3i& t : welded.triangles) tm.add_face(vh[std::size_t(t[0])], vh[std::size_t(t[1])], vh[std::size_t(t[2])]);
  tm.request_vertex_status();
  tm.request_edge_status();
  tm.request_face_status();
  tm.request_face_normals();
  tm.update_face_normals();
  using Decimater = OpenMesh::Decimater::DecimaterT<TriMesh>;
  Decimater dec(tm);
  OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle flipping;
  dec.add(quadric);
  dec.add(flipping);
  dec.module(quadric).unset_max_err();
  // A surface with thin parts (fingers, ears) can run out of collapses within the normal limit
  // before the budget is met: the limit is relaxed in steps until it is.
  // The decimater counts faces with the deleted ones, so each pass starts from a collected mesh.
  for (double deviation : {options.max_normal_deviation_deg, 90.0, 135.0, 179.0}) {
    if (deviation < options.max_normal_deviation_deg) continue;
    dec.module(flipping).set_max_normal_deviation(deviation);
    dec.initialize();
    dec.decimate_to_faces(0, std::size_t(options.target_triangles));
    tm.garbage_collection();
    out.max_normal_deviation_used_deg = deviation;
    if (tm.n_faces() <= std::size_t(options.target_triangles)) break;
  }
  out.vertices.clear();
  out.triangles.clear();
  out.segment.clear();
  for (TriMesh::VertexHandle v : tm.vertices()) {
    const TriMesh::Point& p = tm.point(v);
    out.vertices.emplace_back(p[0], p[1], p[2]);
    out.segment.push_back(tm.property(seg, v));
  }
  for (TriMesh::FaceHandle f : tm.faces()) {
    Eigen::Vector3i t;
    int k = 0;
    for (TriMesh::VertexHandle v : tm.fv_range(f)) t[k++] = v.idx();
    out.triangles.push_back(t);
  }
  if (in.segment.empty()) out.segment.clear();
  out.watertight = Watertight(out.vertices, out.triangles);
  return out;
}

AvatarMesh BuildAvatarMesh(const BodyTemplate& body, const AvatarMeshOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("avatar mesh: " + err);
  AvatarMesh m;
  if (!body.mesh.empty()) {
    m.vertices = body.mesh.vertices;
    m.triangles = body.mesh.triangles;
    m.segment = body.mesh.vertex_segment;
    m.source = "template mesh";
  } else {
    if (body.surface.size() == 0)
      throw InputError("avatar mesh: the template has neither a mesh nor surface points to build one from.");
    const HullMesh h = RebuildSurface(body.surface, options);
    m.vertices = h.vertices;
    m.triangles = h.triangles;
    m.source = "rebuilt from " + std::to_string(body.surface.size()) + " surface points";
  }
  if (m.triangles.empty()) throw InputError("avatar mesh: the " + m.source + " has no triangles.");
  if (m.segment.size() != m.vertices.size() && body.surface.size() > 0) {
    // Each vertex moves with the segment of its nearest surface point.
    const PointGrid grid(body.surface.positions, 0.03);
    m.segment.clear();
    for (const Eigen::Vector3f& v : m.vertices) m.segment.push_back(body.surface.segment[std::size_t(grid.Nearest(v))]);
  }
  if (m.segment.size() != m.vertices.size())
    throw InputError("avatar mesh: the template's mesh has no segments and no surface points to take them from.");
  AvatarMesh out = DecimateAvatarMesh(m, options);
  out.relabelled_vertices = MergeSegmentIslands(&out);
  return out;
}

int MergeSegmentIslands(AvatarMesh* mesh) {
  const std::size_t n = mesh->vertices.size();
  if (mesh->segment.size() != n) return 0;
  std::vector<std::vector<int>> ring(n);
  for (const Eigen::Vector3i& t : mesh->triangles)
    for (int k = 0; k < 3; ++k) {
      ring[std::size_t(t[k])].push_back(t[(k + 1) % 3]);
      ring[std::size_t(t[k])].push_back(t[(k + 2) % 3]);
    }
  int relabelled = 0;
  for (int pass = 0; pass < 8; ++pass) {
    // Connected patches of one segment (through mesh edges); per segment the largest is kept.
    std::vector<int> patch(n, -1), patch_size;
    for (std::size_t i = 0; i < n; ++i) {
      if (patch[i] >= 0) continue;
      const int id = int(patch_size.size());
      patch_size.push_back(0);
      std::vector<int> stack{int(i)};
      patch[i] = id;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        ++patch_size[std::size_t(id)];
        for (int w : ring[std::size_t(v)])
          if (patch[std::size_t(w)] < 0 && mesh->segment[std::size_t(w)] == mesh->segment[i]) {
            patch[std::size_t(w)] = id;
            stack.push_back(w);
          }
      }
    }
    std::map<int, int> largest;  // segment -> its largest patch
    for (std::size_t i = 0; i < n; ++i) {
      auto [it, added] = largest.emplace(mesh->segment[i], patch[i]);
      if (!added && patch_size[std::size_t(patch[i])] > patch_size[std::size_t(it->second)]) it->second = patch[i];
    }
    // A vertex of a stray patch takes the segment most of its neighbours outside the patch have.
    int changed = 0;
    std::vector<int> next = mesh->segment;
    for (std::size_t i = 0; i < n; ++i) {
      if (largest[mesh->segment[i]] == patch[i]) continue;
      std::map<int, int> votes;
      for (int w : ring[i])
        if (patch[std::size_t(w)] != patch[i]) ++votes[mesh->segment[std::size_t(w)]];
      if (votes.empty()) continue;  // inside the stray patch: a later pass reaches it
      int best = -1, best_votes = 0;
      for (const auto& [seg, c] : votes)
        if (c > best_votes) best = seg, best_votes = c;
      next[i] = best;
      ++changed;
    }
    mesh->segment.swap(next);
    relabelled += changed;
    if (changed == 0) break;
  }
  return relabelled;
}

}  // namespace hullcap::exporting
