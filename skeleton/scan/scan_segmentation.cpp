#include "skeleton/scan/scan_segmentation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace

std::vector<int> SegmentScanPoints(const std::vector<Eigen::Vector3f>& points, const CanonicalVolume& vol,
                                   const FrontalView& view, const SilhouetteFeatures& f, const ScanJoints& sj,
                                   const ScanSegmentationOptions& o) {
  using V3 = Eigen::Vector3d;
  using J = HumanoidJoint;
  auto P = [&](J j) { return sj.joint[int(j)]; };
  // Arm runs by row, per side.
  const int rows = view.rows();
  std::array<std::vector<RowRun>, 2> arm_at;
  std::array<int, 2> first_arm_row{rows, rows};
  for (int side = 0; side < 2; ++side) {
    arm_at[side].assign(rows, RowRun{-1, 0, -1});
    for (const RowRun& r : f.arm_rows[side]) {
      if (r.v >= 0 && r.v < rows) arm_at[side][r.v] = r;
      first_arm_row[side] = std::min(first_arm_row[side], r.v);
    }
  }
  struct Chain {
    V3 root, mid, end, tip;  // joint centres along the chain and the bone end
    int base;                // joint index of the chain's first joint
  };
  const Chain arm[2] = {{P(J::kLeftArm), P(J::kLeftForeArm), P(J::kLeftHand), sj.hand_end[0], int(J::kLeftArm)},
                        {P(J::kRightArm), P(J::kRightForeArm), P(J::kRightHand), sj.hand_end[1], int(J::kRightArm)}};
  const Chain leg[2] = {{P(J::kLeftUpLeg), P(J::kLeftLeg), P(J::kLeftFoot), sj.toe[0], int(J::kLeftUpLeg)},
                        {P(J::kRightUpLeg), P(J::kRightLeg), P(J::kRightFoot), sj.toe[1], int(J::kRightUpLeg)}};
  const double neck_half = 0.5 * (f.neck[0].x() - f.neck[1].x()) * view.pixel + o.neck_margin;
  auto above = [](const V3& c, const V3& origin, const V3& towards) { return (c - origin).dot(towards - origin) > 0; };

  std::vector<int> label(points.size(), int(J::kHips));
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t n) {
    const V3 c = vol.FromWorld(points[n].cast<double>());
    const int u = int(std::lround(view.U(c.x()))), v = int(std::lround(view.V(c.z())));
    // 1. Arms.
    for (int side = 0; side < 2; ++side) {
      const Chain& a = arm[side];
      bool in_arm = false;
      if (v >= 0 && v < rows && arm_at[side][v].v >= 0) {
        const RowRun& r = arm_at[side][v];
        in_arm = u >= r.u0 - o.arm_run_margin_px && u <= r.u1 + o.arm_run_margin_px;
      } else if (v < first_arm_row[side]) {
        const double sigma = side == 0 ? 1.0 : -1.0;
        const double pit_l = view.L(f.armpit[side].x());
        in_arm = sigma * (c.x() - pit_l) > 0 && above(c, a.root, a.mid);
      }
      if (!in_arm) continue;
      if (!above(c, a.root, a.mid)) {
        label[n] = int(J::kChest);
        return;
      }
      // Beyond the shoulder: the nearest bone of the arm. Planes normal to the distal bone would
      // cut a bent elbow wrongly (the upper arm's front would fall beyond the forearm's plane).
      const double du = SegmentDistance(c, a.root, a.mid), df = SegmentDistance(c, a.mid, a.end),
                   dh = SegmentDistance(c, a.end, a.tip);
      int j = a.base;
      if (df < du) j = a.base + 1;
      if (dh < std::min(du, df) && above(c, a.end, a.tip)) j = a.base + 2;
      label[n] = j;
      return;
    }
    // 2. Legs: beyond the nearer hip's plane.
    int best_side = -1;
    double best_d = 1e18;
    for (int side = 0; side < 2; ++side) {
      if (!above(c, leg[side].root, leg[side].mid)) continue;
      const double d = (c - leg[side].root).norm();
      if (d < best_d) best_d = d, best_side = side;
    }
    if (best_side >= 0) {
      const Chain& g = leg[best_side];
      int j = g.base;
      if (above(c, g.mid, g.end)) j = g.base + 1;
      // The ankle's plane is normal to the shin.
      if ((c - g.end).dot(g.end - g.mid) > 0) j = g.base + 2;
      label[n] = j;
      return;
    }
    // 3. Trunk.
    int j = int(J::kHips);
    if (above(c, P(J::kSpine), P(J::kChest))) j = int(J::kSpine);
    if (above(c, P(J::kChest), P(J::kNeck))) j = int(J::kChest);
    const bool in_neck_width = std::abs(c.x() - P(J::kNeck).x()) <= neck_half;
    if (above(c, P(J::kNeck), P(J::kHead)) && in_neck_width) j = int(J::kNeck);
    if (above(c, P(J::kHead), sj.head_top) && in_neck_width) j = int(J::kHead);
    if (above(c, P(J::kHead), sj.head_top) && c.z() > P(J::kHead).z()) j = int(J::kHead);
    label[n] = j;
  });
  return label;
}

}  // namespace hullcap
