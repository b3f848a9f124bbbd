#include "skeleton/scan/scan_view.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hullcap {

Eigen::Vector3i CanonicalVolume::IndexOf(const Eigen::Vector3d& c) const {
  const Eigen::Vector3d f = (c - min) / spacing;
  return {int(std::lround(f.x())), int(std::lround(f.y())), int(std::lround(f.z()))};
}

CanonicalVolume ResampleCanonical(const OccupancyGrid& body, const ScanBody& frame) {
  CanonicalVolume cv;
  const VoxelGrid& g = body.grid;
  const double s = g.voxel_size;
  cv.spacing = s;
  cv.up = frame.up.normalized();
  cv.forward = frame.forward.normalized();
  cv.left = -frame.right.normalized();
  cv.world_origin = Eigen::Vector3d(frame.centroid.x(), frame.centroid.y(), 0.0);
  // Extent: the cropped grid's corners in canonical coordinates (a slight overestimate when turned).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d w = g.origin + s * Eigen::Vector3d((c & 1) ? g.dims.x() : 0, (c & 2) ? g.dims.y() : 0,
                                                             (c & 4) ? g.dims.z() : 0);
    const Eigen::Vector3d q = cv.FromWorld(w);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // Canonical z keeps the hull's own voxel layers (no resampling along z).
  lo.z() = g.origin.z() + 0.5 * s;
  hi.z() = g.origin.z() + (g.dims.z() - 0.5) * s;
  cv.min = Eigen::Vector3d(std::floor(lo.x() / s) * s, std::floor(lo.y() / s) * s, lo.z());
  cv.dims = Eigen::Vector3i(int(std::ceil((hi.x() - cv.min.x()) / s)) + 1, int(std::ceil((hi.y() - cv.min.y()) / s)) + 1,
                            g.dims.z());
  cv.occupied.assign(std::size_t(cv.dims.x()) * cv.dims.y() * cv.dims.z(), 0);
  const int nx = cv.dims.x(), ny = cv.dims.y();
  tbb::parallel_for(0, cv.dims.z(), [&](int k) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const Eigen::Vector3d w = cv.ToWorld(cv.Centre(i, j, k));
        const Eigen::Vector3d f = (w - g.origin) / s;
        const int a = int(std::floor(f.x())), b = int(std::floor(f.y()));
        if (a < 0 || b < 0 || a >= g.dims.x() || b >= g.dims.y()) continue;
        if (body.occupied[std::size_t(g.Index(a, b, k))])
          cv.occupied[std::size_t(i) + std::size_t(nx) * (j + std::size_t(ny) * k)] = 1;
      }
  });
  return cv;
}

double FrontalView::DepthCentre(int u, int v) const {
  if (!Body(u, v)) return std::numeric_limits<double>::quiet_NaN();
  return d0 + 0.5 * pixel * (double(front.at<std::int16_t>(v, u)) + double(back.at<std::int16_t>(v, u)));
}

FrontalView RenderFrontal(const CanonicalVolume& vol) {
  FrontalView view;
  const int nx = vol.dims.x(), ny = vol.dims.y(), nz = vol.dims.z();
  view.pixel = vol.spacing;
  view.l0 = vol.min.x();
  view.d0 = vol.min.y();
  view.z0 = vol.min.z() + (nz - 1) * vol.spacing;
  view.mask = cv::Mat::zeros(nz, nx, CV_8UC1);
  view.front = cv::Mat(nz, nx, CV_16SC1, cv::Scalar(-1));
  view.back = cv::Mat(nz, nx, CV_16SC1, cv::Scalar(-1));
  tbb::parallel_for(0, nz, [&](int k) {
    const int v = nz - 1 - k;
    for (int j = 0; j < ny; ++j) {
      const std::uint8_t* row = vol.occupied.data() + std::size_t(nx) * (j + std::size_t(ny) * k);
      for (int i = 0; i < nx; ++i) {
        if (!row[i]) continue;
        view.mask.at<std::uint8_t>(v, i) = 255;
        std::int16_t& f = view.front.at<std::int16_t>(v, i);
        std::int16_t& b = view.back.at<std::int16_t>(v, i);
        if (f < 0 || j > f) f = std::int16_t(j);
        if (b < 0 || j < b) b = std::int16_t(j);
      }
    }
  });
  return view;
}

}  // namespace hullcap
