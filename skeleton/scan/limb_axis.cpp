#include "skeleton/scan/limb_axis.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <climits>
#include <cmath>

namespace hullcap {

namespace {
using V3 = Eigen::Vector3d;
}

AxisLine FitAxisLine(const std::vector<V3>& p, int first, int last) {
  AxisLine line;
  first = std::max(first, 0);
  last = std::min(last, int(p.size()));
  if (last - first < 2) return line;
  V3 c = V3::Zero();
  for (int i = first; i < last; ++i) c += p[i];
  c /= double(last - first);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = first; i < last; ++i) C += (p[i] - c) * (p[i] - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  V3 d = eig.eigenvectors().col(2).normalized();
  if (d.dot(p[last - 1] - p[first]) < 0) d = -d;
  line.point = c;
  line.direction = d;
  // The two smaller eigenvalues are the squared distances from the line, summed.
  line.rms = std::sqrt(std::max(0.0, eig.eigenvalues()(0) + eig.eigenvalues()(1)) / double(last - first));
  return line;
}

LimbAxis TraceLimbAxis(const CanonicalVolume& vol, const std::vector<std::uint8_t>& member, double band) {
  LimbAxis out;
  const int nx = vol.dims.x(), ny = vol.dims.y(), nz = vol.dims.z();
  auto index = [&](int i, int j, int k) { return std::size_t(i) + std::size_t(nx) * (j + std::size_t(ny) * k); };
  // Bounding box of the limb, one voxel of margin for the neighbour tests.
  Eigen::Vector3i lo(INT_MAX, INT_MAX, INT_MAX), hi(INT_MIN, INT_MIN, INT_MIN);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        if (member[index(i, j, k)]) {
          lo = lo.cwiseMin(Eigen::Vector3i(i, j, k));
          hi = hi.cwiseMax(Eigen::Vector3i(i, j, k));
          ++out.voxel_count;
        }
  if (out.voxel_count == 0) return out;
  const Eigen::Vector3i ext = hi - lo + Eigen::Vector3i::Ones();
  auto local = [&](int i, int j, int k) {
    return std::size_t(i - lo.x()) + std::size_t(ext.x()) * ((j - lo.y()) + std::size_t(ext.y()) * (k - lo.z()));
  };
  const std::size_t n = std::size_t(ext.x()) * ext.y() * ext.z();
  std::vector<int> dist(n, INT_MAX);
  // Dial's algorithm over the chamfer weights 3 (face), 4 (edge), 5 (corner): distance = w * s / 3.
  std::vector<std::vector<Eigen::Vector3i>> buckets(1);
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        if (member[index(i, j, k)] != 2) continue;
        bool root = false;
        for (int dz = -1; dz <= 1 && !root; ++dz)
          for (int dy = -1; dy <= 1 && !root; ++dy)
            for (int dx = -1; dx <= 1 && !root; ++dx) {
              const int a = i + dx, b = j + dy, c = k + dz;
              if (vol.At(a, b, c) && !member[index(a, b, c)]) root = true;
            }
        if (root) {
          dist[local(i, j, k)] = 0;
          buckets[0].push_back({i, j, k});
        }
      }
  if (buckets[0].empty()) return out;
  int max_d = 0;
  for (std::size_t b = 0; b < buckets.size(); ++b) {
    for (std::size_t q = 0; q < buckets[b].size(); ++q) {
      const Eigen::Vector3i v = buckets[b][q];
      if (dist[local(v.x(), v.y(), v.z())] != int(b)) continue;
      max_d = std::max(max_d, int(b));
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int m = std::abs(dx) + std::abs(dy) + std::abs(dz);
            if (m == 0) continue;
            const int a = v.x() + dx, bb = v.y() + dy, c = v.z() + dz;
            if (a < lo.x() || bb < lo.y() || c < lo.z() || a > hi.x() || bb > hi.y() || c > hi.z()) continue;
            if (!member[index(a, bb, c)]) continue;
            const int nd = int(b) + 2 + m;  // 3, 4, 5
            int& d = dist[local(a, bb, c)];
            if (nd < d) {
              d = nd;
              if (std::size_t(nd) >= buckets.size()) buckets.resize(std::size_t(nd) + 1);
              buckets[std::size_t(nd)].push_back({a, bb, c});
            }
          }
    }
    std::vector<Eigen::Vector3i>().swap(buckets[b]);
  }
  const double unit = vol.spacing / 3.0;
  out.length = max_d * unit;
  const int bands = std::max(1, int(std::ceil(out.length / band + 1e-9)));
  std::vector<V3> sum(std::size_t(bands), V3::Zero());
  std::vector<int> count(std::size_t(bands), 0);
  V3 tip_sum = V3::Zero();
  int tip_n = 0;
  for (int k = lo.z(); k <= hi.z(); ++k)
    for (int j = lo.y(); j <= hi.y(); ++j)
      for (int i = lo.x(); i <= hi.x(); ++i) {
        const int d = dist[local(i, j, k)];
        if (d == INT_MAX) continue;
        const double g = d * unit;
        const int b = std::min(bands - 1, int(g / band));
        const V3 c = vol.Centre(i, j, k);
        sum[std::size_t(b)] += c;
        ++count[std::size_t(b)];
        if (g >= out.length - 0.01) tip_sum += c, ++tip_n;
      }
  for (int b = 0; b < bands; ++b) {
    if (count[std::size_t(b)] == 0) continue;
    out.centre.push_back(sum[std::size_t(b)] / count[std::size_t(b)]);
    out.distance.push_back((b + 0.5) * band);
    out.voxels.push_back(count[std::size_t(b)]);
  }
  out.tip = tip_sum / std::max(1, tip_n);
  out.ok = out.centre.size() >= 2;
  return out;
}

LimbBend FindLimbBend(const std::vector<V3>& c, int first, int last, int min_points, double exclude) {
  LimbBend best;
  first = std::max(first, 0);
  last = std::min(last, int(c.size()));
  if (last - first < 2 * min_points) return best;
  // Cumulative length along the centreline, for the exclusion around the split.
  std::vector<double> along(c.size(), 0.0);
  for (std::size_t i = 1; i < c.size(); ++i) along[i] = along[i - 1] + (c[i] - c[i - 1]).norm();
  double best_cost = 1e300;
  for (int split = first + min_points; split + min_points <= last; ++split) {
    const double at = 0.5 * (along[std::size_t(split - 1)] + along[std::size_t(split)]);
    int p_end = split, d_begin = split;
    while (p_end > first && at - along[std::size_t(p_end - 1)] < exclude) --p_end;
    while (d_begin < last && along[std::size_t(d_begin)] - at < exclude) ++d_begin;
    if (p_end - first < min_points || last - d_begin < min_points) continue;
    const AxisLine a = FitAxisLine(c, first, p_end), b = FitAxisLine(c, d_begin, last);
    const double cost = a.rms * a.rms * (p_end - first) + b.rms * b.rms * (last - d_begin);
    if (cost < best_cost) {
      best_cost = cost;
      best.found = true;
      best.split = split;
      best.proximal = a;
      best.distal = b;
    }
  }
  if (!best.found) return best;
  const V3 &p0 = best.proximal.point, &u = best.proximal.direction, &q0 = best.distal.point, &v = best.distal.direction;
  best.angle_deg = std::acos(std::clamp(u.dot(v), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
  // Closest points of the two lines (nearly parallel lines: the split's own centre).
  const V3 w = p0 - q0;
  const double a = 1, b = u.dot(v), cc = 1, d = u.dot(w), e = v.dot(w);
  const double den = a * cc - b * b;
  if (den < 1e-6) {
    best.joint = 0.5 * (c[std::size_t(best.split - 1)] + c[std::size_t(best.split)]);
    best.gap = 0;
    return best;
  }
  const double s = (b * e - cc * d) / den, t = (a * e - b * d) / den;
  const V3 pa = p0 + s * u, pb = q0 + t * v;
  best.joint = 0.5 * (pa + pb);
  best.gap = (pa - pb).norm();
  return best;
}

}  // namespace hullcap
