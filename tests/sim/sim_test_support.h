// Shared fixtures and independent reference implementations for the simulator's tests.
#pragma once

#include "rigs/ring_rig.h"
#include "sim/performer.h"

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace hullcap::sim::testing {

// One performer per test program: building the skin takes about a second.
inline const Performer& AveragePerformer() {
  static const Performer p{PerformerOptions{}};
  return p;
}

inline Rig SmallRing(int width = 160, int height = 120) {
  RingRigOptions o;
  o.width = width;
  o.height = height;
  return MakeRingRig(o);
}

// Moller-Trumbore: distance along the ray to the nearest triangle hit, or infinity.
inline double RayMeshDistance(const TriangleMesh& mesh, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          c = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector3d e1 = b - a, e2 = c - a, p = dir.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) continue;
    const double inv = 1.0 / det;
    const Eigen::Vector3d s = origin - a;
    const double u = s.dot(p) * inv;
    if (u < 0 || u > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = dir.dot(q) * inv;
    if (v < 0 || u + v > 1) continue;
    const double d = e2.dot(q) * inv;
    if (d > 0 && d < best) best = d;
  }
  return best;
}

// Generalised winding number (sum of signed solid angles / 4 pi, van Oosterom & Strackee):
// about 1 inside a closed outward-oriented mesh, 0 outside, 2 where two parts overlap.
inline double WindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& x) {
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>() - x, b = mesh.vertices[t[1]].cast<double>() - x,
                          c = mesh.vertices[t[2]].cast<double>() - x;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * 3.14159265358979323846);
}

}  // namespace hullcap::sim::testing

namespace hullcap::sim::testing {

// Brute-force ray casting, sped up by bounding spheres around runs of 64 triangles (the skin's
// triangles come in grid order, so runs are compact).
class RayCaster {
 public:
  explicit RayCaster(const TriangleMesh& mesh) : mesh_(mesh) {
    for (std::size_t b = 0; b < mesh.triangles.size(); b += 64) {
      const std::size_t e = std::min(mesh.triangles.size(), b + 64);
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (std::size_t t = b; t < e; ++t)
        for (int k = 0; k < 3; ++k) c += mesh.vertices[mesh.triangles[t][k]].cast<double>();
      c /= double(3 * (e - b));
      double r = 0;
      for (std::size_t t = b; t < e; ++t)
        for (int k = 0; k < 3; ++k) r = std::max(r, (mesh.vertices[mesh.triangles[t][k]].cast<double>() - c).norm());
      chunks_.push_back({c, r + 1e-6, b, e});
    }
  }
  // True when the ray (unit direction) hits any triangle in front of its origin.
  bool Hits(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    for (const Chunk& ch : chunks_) {
      const Eigen::Vector3d oc = ch.centre - o;
      const double along = oc.dot(d);
      if ((oc - along * d).squaredNorm() > ch.radius * ch.radius) continue;
      for (std::size_t t = ch.begin; t < ch.end; ++t) {
        const auto& tri = mesh_.triangles[t];
        const Eigen::Vector3d a = mesh_.vertices[tri[0]].cast<double>(), b = mesh_.vertices[tri[1]].cast<double>(),
                              c = mesh_.vertices[tri[2]].cast<double>();
        const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-18) continue;
        const double inv = 1.0 / det;
        const Eigen::Vector3d s = o - a;
        const double u = s.dot(p) * inv;
        if (u < 0 || u > 1) continue;
        const Eigen::Vector3d q = s.cross(e1);
        const double v = d.dot(q) * inv;
        if (v < 0 || u + v > 1) continue;
        if (e2.dot(q) * inv > 0) return true;
      }
    }
    return false;
  }

 private:
  struct Chunk {
    Eigen::Vector3d centre;
    double radius;
    std::size_t begin, end;
  };
  const TriangleMesh& mesh_;
  std::vector<Chunk> chunks_;
};

}  // namespace hullcap::sim::testing
