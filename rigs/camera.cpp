#include "rigs/camera.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace hullcap {

bool Camera::HasDistortion() const {
  for (double d : dist)
    if (d != 0.0) return true;
  return false;
}

Eigen::Vector3d Camera::Centre() const { return -cam_from_world_R.transpose() * cam_from_world_t; }

Eigen::Vector2d Camera::NormalizedToPixel(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  return {K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2)};
}

Eigen::Vector2d Camera::PixelToNormalized(const Eigen::Vector2d& uv) const {
  // Undo the affine part, then solve distort(x) = xd by Gauss-Newton with the analytic Jacobian.
  const double yd = (uv.y() - K(1, 2)) / K(1, 1);
  const double xd = (uv.x() - K(0, 2) - K(0, 1) * yd) / K(0, 0);
  if (!HasDistortion()) return {xd, yd};
  const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
  double x = xd, y = yd;
  for (int it = 0; it < 30; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);  // d radial / d r2
    const double fx = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
    const double fy = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
    const double j00 = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    const double j01 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j10 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j11 = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = j00 * j11 - j01 * j10;
    if (std::abs(det) < 1e-15) break;
    const double dx = (j11 * fx - j01 * fy) / det;
    const double dy = (-j10 * fx + j00 * fy) / det;
    x -= dx;
    y -= dy;
    if (dx * dx + dy * dy < 1e-26) break;
  }
  return {x, y};
}

bool Camera::Project(const Eigen::Vector3d& X_world, Eigen::Vector2d* uv, double min_depth) const {
  const Eigen::Vector3d Xc = ToCamera(X_world);
  if (Xc.z() <= min_depth) return false;
  *uv = NormalizedToPixel({Xc.x() / Xc.z(), Xc.y() / Xc.z()});
  return true;
}

void Camera::ProjectBatch(const float* xyz, std::size_t n, float* uv, std::uint8_t* in_front) const {
  const Eigen::Matrix3f R = cam_from_world_R.cast<float>();
  const Eigen::Vector3f t = cam_from_world_t.cast<float>();
  const float fxf = float(K(0, 0)), sf = float(K(0, 1)), cxf = float(K(0, 2));
  const float fyf = float(K(1, 1)), cyf = float(K(1, 2));
  const float k1 = float(dist[0]), k2 = float(dist[1]), p1 = float(dist[2]), p2 = float(dist[3]),
              k3 = float(dist[4]);
  auto body = [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const float X = xyz[3 * i], Y = xyz[3 * i + 1], Z = xyz[3 * i + 2];
      const float xc = R(0, 0) * X + R(0, 1) * Y + R(0, 2) * Z + t.x();
      const float yc = R(1, 0) * X + R(1, 1) * Y + R(1, 2) * Z + t.y();
      const float zc = R(2, 0) * X + R(2, 1) * Y + R(2, 2) * Z + t.z();
      const bool front = zc > 1e-6f;
      const float iz = front ? 1.0f / zc : 0.0f;
      const float x = xc * iz, y = yc * iz;
      const float r2 = x * x + y * y;
      const float radial = 1.0f + r2 * (k1 + r2 * (k2 + r2 * k3));
      const float xd = x * radial + 2.0f * p1 * x * y + p2 * (r2 + 2.0f * x * x);
      const float yd = y * radial + p1 * (r2 + 2.0f * y * y) + 2.0f * p2 * x * y;
      uv[2 * i] = fxf * xd + sf * yd + cxf;
      uv[2 * i + 1] = fyf * yd + cyf;
      in_front[i] = front ? 1 : 0;
    }
  };
  constexpr std::size_t kGrain = 16384;
  if (n < 2 * kGrain) {
    body(0, n);
  } else {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  }
}

Eigen::Vector3d Camera::PixelRay(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xn = PixelToNormalized(uv);
  return (cam_from_world_R.transpose() * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
}

}  // namespace hullcap
