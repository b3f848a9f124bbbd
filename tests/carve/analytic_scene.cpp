#include "tests/carve/analytic_scene.h"

#include "rigs/ring_rig.h"

#include <tbb/parallel_for.h>

#include <map>
#include <mutex>

namespace hullcap::testing {

Primitive Primitive::Capsule(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  Primitive p;
  p.kind = kCapsule;
  p.a = a;
  p.b = b;
  p.radius = r;
  return p;
}

Primitive Primitive::Box(const Eigen::Vector3d& centre, const Eigen::Vector3d& half) {
  Primitive p;
  p.kind = kBox;
  p.centre = centre;
  p.half = half;
  return p;
}

double Primitive::SignedDistance(const Eigen::Vector3d& p) const {
  if (kind == kBox) {
    const Eigen::Vector3d q = (p - centre).cwiseAbs() - half;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm() - radius;
}

bool Primitive::Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  if (kind == kBox) {
    double t0 = 0, t1 = 1e30;
    for (int i = 0; i < 3; ++i) {
      const double lo = centre[i] - half[i], hi = centre[i] + half[i];
      if (std::abs(d[i]) < 1e-15) {
        if (o[i] < lo || o[i] > hi) return false;
        continue;
      }
      double ta = (lo - o[i]) / d[i], tb = (hi - o[i]) / d[i];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  }
  // Closest approach between the segment a-b and the ray as a long segment o-(o + L d)
  // (Ericson, Real-Time Collision Detection, 5.1.9), compared with the radius.
  const double L = 100.0;
  const Eigen::Vector3d d1 = b - a, d2 = L * d, r = a - o;
  const double A = d1.squaredNorm(), E = d2.squaredNorm(), F = d2.dot(r);
  double s = 0, t = 0;
  if (A <= 1e-18) {
    t = std::clamp(F / E, 0.0, 1.0);
  } else {
    const double C = d1.dot(r), B = d1.dot(d2), denom = A * E - B * B;
    s = denom > 1e-18 ? std::clamp((B * F - C * E) / denom, 0.0, 1.0) : 0.0;
    t = (B * s + F) / E;
    if (t < 0) {
      t = 0;
      s = std::clamp(-C / A, 0.0, 1.0);
    } else if (t > 1) {
      t = 1;
      s = std::clamp((B - C) / A, 0.0, 1.0);
    }
  }
  return ((a + s * d1) - (o + t * d2)).squaredNorm() <= radius * radius;
}

double Shape::SignedDistance(const Eigen::Vector3d& p) const {
  double d = 1e30;
  for (const Primitive& q : parts) d = std::min(d, q.SignedDistance(p));
  return d;
}

bool Shape::Hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  for (const Primitive& q : parts)
    if (q.Hit(o, d)) return true;
  return false;
}

Shape StickFigure() {
  using V = Eigen::Vector3d;
  Shape s;
  s.parts.push_back(Primitive::Capsule(V(0, 0, 1.0), V(0, 0, 1.35), 0.16));          // torso
  s.parts.push_back(Primitive::Sphere(V(0, 0.02, 1.62), 0.11));                       // head
  s.parts.push_back(Primitive::Capsule(V(-0.1, 0, 0.9), V(-0.12, 0.02, 0.08), 0.07)); // legs
  s.parts.push_back(Primitive::Capsule(V(0.1, 0, 0.9), V(0.14, -0.03, 0.08), 0.07));
  s.parts.push_back(Primitive::Capsule(V(-0.22, 0, 1.42), V(-0.55, 0.05, 1.05), 0.045));  // arms, abducted
  s.parts.push_back(Primitive::Capsule(V(0.22, 0, 1.42), V(0.6, 0.1, 1.25), 0.045));
  s.parts.push_back(Primitive::Box(V(-0.12, 0.06, 0.04), V(0.05, 0.12, 0.04)));            // feet
  s.parts.push_back(Primitive::Box(V(0.14, 0.03, 0.04), V(0.05, 0.12, 0.04)));
  return s;
}

RayCache::RayCache(const Rig& rig) : rig_(rig), rays_(rig.cameras.size()) {
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const Camera& cam = rig_.cameras[c];
    rays_[c].resize(std::size_t(cam.width) * cam.height);
    tbb::parallel_for(0, cam.height, [&](int v) {
      for (int u = 0; u < cam.width; ++u)
        rays_[c][std::size_t(v) * cam.width + u] = cam.PixelRay(Eigen::Vector2d(u, v)).cast<float>();
    });
  }
}

std::vector<cv::Mat> RayCache::Render(const Shape& shape) const {
  std::vector<cv::Mat> masks;
  for (std::size_t c = 0; c < rig_.cameras.size(); ++c) {
    const Camera& cam = rig_.cameras[c];
    cv::Mat m(cam.height, cam.width, CV_8UC1, cv::Scalar(0));
    const Eigen::Vector3d o = cam.Centre();
    tbb::parallel_for(0, cam.height, [&](int v) {
      std::uint8_t* row = m.ptr<std::uint8_t>(v);
      for (int u = 0; u < cam.width; ++u)
        row[u] = shape.Hit(o, rays_[c][std::size_t(v) * cam.width + u].cast<double>().normalized()) ? 255 : 0;
    });
    masks.push_back(m);
  }
  return masks;
}

const RayCache& RingRayCache(int width, int height) {
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::unique_ptr<RayCache>> caches;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = caches[{width, height}];
  if (!slot) {
    RingRigOptions o;
    o.width = width;
    o.height = height;
    slot = std::make_unique<RayCache>(MakeRingRig(o));
  }
  return *slot;
}

OccupancyGrid ShapeOccupancy(const Shape& shape, const VoxelGrid& grid) {
  OccupancyGrid occ;
  occ.grid = grid;
  occ.occupied.assign(std::size_t(grid.Count()), 0);
  tbb::parallel_for(0, grid.dims.z(), [&](int k) {
    for (int j = 0; j < grid.dims.y(); ++j)
      for (int i = 0; i < grid.dims.x(); ++i)
        occ.occupied[grid.Index(i, j, k)] = shape.SignedDistance(grid.Centre(i, j, k)) < 0 ? 1 : 0;
  });
  return occ;
}

}  // namespace hullcap::testing
