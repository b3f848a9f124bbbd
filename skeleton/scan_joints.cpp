#include "skeleton/scan_joints.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {

using V3 = Eigen::Vector3d;

struct Slice {
  int count = 0;
  double l = 0, d = 0;
};

// Occupied voxels of the canonical layer of picture row v with columns u0..u1 (all depths).
Slice SliceOf(const CanonicalVolume& vol, const FrontalView& view, int v, int u0, int u1) {
  Slice s;
  const int k = vol.dims.z() - 1 - v;
  if (k < 0 || k >= vol.dims.z()) return s;
  u0 = std::max(u0, 0);
  u1 = std::min(u1, vol.dims.x() - 1);
  double sl = 0, sd = 0;
  for (int j = 0; j < vol.dims.y(); ++j) {
    const std::uint8_t* row = vol.occupied.data() + std::size_t(vol.dims.x()) * (j + std::size_t(vol.dims.y()) * k);
    for (int i = u0; i <= u1; ++i)
      if (row[i]) ++s.count, sl += i, sd += j;
  }
  if (s.count) {
    s.l = view.L(sl / s.count);
    s.d = vol.min.y() + vol.spacing * (sd / s.count);
  }
  return s;
}

struct Line {
  V3 c = V3::Zero(), dir = V3::UnitZ();
  V3 AtZ(double z) const { return c + dir * ((z - c.z()) / (std::abs(dir.z()) > 1e-6 ? dir.z() : 1e-6)); }
};

// Least-squares line through points; dir points from the first towards the last point.
Line FitLine(const std::vector<V3>& p) {
  Line line;
  if (p.empty()) return line;
  V3 c = V3::Zero();
  for (const V3& x : p) c += x;
  c /= double(p.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const V3& x : p) C += (x - c) * (x - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  V3 d = eig.eigenvectors().col(2);
  if (d.dot(p.back() - p.front()) < 0) d = -d;
  line.c = c;
  line.dir = d.normalized();
  return line;
}

}  // namespace

std::string ScanJointRatios::Check() const {
  for (double r : {shoulder_below_top, head_joint_below_top, neck_below_top, spine_fraction, chest_fraction, upper_arm, hand,
                   knee_fraction, ankle_height})
    if (!(r > 0 && r < 1)) return "every joint ratio must be a fraction in (0, 1).";
  if (!(spine_fraction < chest_fraction)) return "spine_fraction must be below chest_fraction.";
  if (!(head_joint_below_top < neck_below_top && neck_below_top < shoulder_below_top))
    return "head_joint_below_top < neck_below_top < shoulder_below_top must hold.";
  if (!std::isfinite(hip_above_crotch_base) || !(hip_above_crotch_width >= 0)) return "hip ratios must be finite, width >= 0.";
  return "";
}

ScanJoints FindScanJoints(const CanonicalVolume& vol, const FrontalView& view, const SilhouetteFeatures& f,
                          const ScanJointRatios& r) {
  ScanJoints out;
  const double s = view.pixel;
  const double H = f.height_px * s;
  out.height = H;
  const double floor_z = view.Z(f.bottom_row + 0.5);
  const double top_z = view.Z(f.top_row - 0.5);
  auto row_of_z = [&](double z) { return int(std::lround(view.V(z))); };
  auto fail = [&](const std::string& why) {
    out.ok = false;
    out.reason = why;
    return out;
  };
  const double mid_u = f.crotch.x();
  auto torso_slice = [&](double z) {
    const int v = row_of_z(z);
    // The run containing the midline column.
    int u0 = int(std::lround(mid_u)), u1 = u0;
    if (!view.Body(u0, v)) return Slice{};
    while (view.Body(u0 - 1, v)) --u0;
    while (view.Body(u1 + 1, v)) ++u1;
    Slice sl = SliceOf(vol, view, v, u0, u1);
    return sl;
  };

  // Head top: the topmost 1 cm of voxels.
  {
    double sl = 0, sd = 0;
    int n = 0;
    const int vmax = f.top_row + std::max(1, int(std::lround(0.01 / s)));
    for (int v = f.top_row; v <= vmax; ++v) {
      const Slice sc = SliceOf(vol, view, v, f.bbox.x, f.bbox.x + f.bbox.width - 1);
      sl += sc.l * sc.count, sd += sc.d * sc.count, n += sc.count;
    }
    if (n == 0) return fail("The head top could not be measured.");
    out.head_top = V3(sl / n, sd / n, top_z);
  }

  // Neck and head joints: the neck's slice at its narrowest row.
  {
    const int v = f.neck_row;
    const int u0 = int(std::lround(f.neck[1].x() + 0.5)), u1 = int(std::lround(f.neck[0].x() - 0.5));
    const Slice sl = SliceOf(vol, view, v, u0, u1);
    if (sl.count == 0) return fail("The neck could not be measured.");
    out.joint[int(HumanoidJoint::kNeck)] = V3(sl.l, sl.d - r.neck_back * H, top_z - r.neck_below_top * H);
    out.joint[int(HumanoidJoint::kHead)] = V3(sl.l, sl.d - r.head_back * H, top_z - r.head_joint_below_top * H);
  }

  // Arms.
  for (int side = 0; side < 2; ++side) {
    LimbCentreline& arm = out.arm[side];
    for (const RowRun& run : f.arm_rows[side]) {
      const Slice sl = SliceOf(vol, view, run.v, run.u0, run.u1);
      if (sl.count == 0) continue;
      arm.points.push_back(V3(sl.l, sl.d, view.Z(run.v)));
      arm.area.push_back(sl.count * s * s);
    }
    if (arm.points.size() < 6) return fail(std::string("The ") + (side == 0 ? "left" : "right") + " arm is too short.");
    const double pit_z = view.Z(f.armpit[side].y());
    std::vector<V3> upper;
    for (const V3& p : arm.points)
      if (p.z() <= pit_z - 0.01 * H && p.z() >= pit_z - 0.07 * H) upper.push_back(p);
    if (upper.size() < 3) return fail("The upper arm could not be measured.");
    const Line ul = FitLine(upper);
    const V3 gh = ul.AtZ(top_z - r.shoulder_below_top * H);
    // Elbow: on the centreline, upper_arm * H from the shoulder.
    V3 elbow = arm.points.back();
    for (std::size_t i = 1; i < arm.points.size(); ++i) {
      const double a = (arm.points[i - 1] - gh).norm(), b = (arm.points[i] - gh).norm();
      const double want = r.upper_arm * H;
      if (a < want && b >= want) {
        const double t = (want - a) / std::max(1e-9, b - a);
        elbow = arm.points[i - 1] + t * (arm.points[i] - arm.points[i - 1]);
        break;
      }
    }
    const V3 tip(view.L(f.hand_tip[side].x()), arm.points.back().y(), view.Z(f.hand_tip[side].y()));
    const V3 wrist = tip + r.hand * H * (elbow - tip).normalized();
    const V3 hand_end = wrist + r.hand_length * H * (tip - wrist).normalized();
    const int base = side == 0 ? int(HumanoidJoint::kLeftArm) : int(HumanoidJoint::kRightArm);
    out.joint[base] = gh;
    out.joint[base + 1] = elbow;
    out.joint[base + 2] = wrist;
    out.hand_end[side] = hand_end;
  }

  // Pelvis width, just above the hip joints.
  {
    const int v = row_of_z(floor_z + 0.60 * H);
    int u0 = int(std::lround(mid_u)), u1 = u0;
    if (!view.Body(u0, v)) return fail("The pelvis could not be measured.");
    while (view.Body(u0 - 1, v)) --u0;
    while (view.Body(u1 + 1, v)) ++u1;
    out.pelvis_half_width = 0.5 * (u1 - u0 + 1) * s;
  }
  const double crotch_z = view.Z(f.crotch.y());
  const double hip_z = crotch_z + r.hip_above_crotch_base * H + r.hip_above_crotch_width * out.pelvis_half_width;

  // Legs.
  for (int side = 0; side < 2; ++side) {
    LimbCentreline& leg = out.leg[side];
    for (const RowRun& run : f.leg_rows[side]) {
      const Slice sl = SliceOf(vol, view, run.v, run.u0, run.u1);
      if (sl.count == 0) continue;
      leg.points.push_back(V3(sl.l, sl.d, view.Z(run.v)));
      leg.area.push_back(sl.count * s * s);
    }
    std::vector<V3> thigh, shin;
    for (const V3& p : leg.points) {
      if (p.z() <= crotch_z - 0.03 * H && p.z() >= crotch_z - 0.15 * H) thigh.push_back(p);
      if (p.z() >= floor_z + 0.05 * H && p.z() <= floor_z + 0.11 * H) shin.push_back(p);
    }
    if (thigh.size() < 3 || shin.size() < 3) return fail("The legs could not be measured.");
    const V3 hip = FitLine(thigh).AtZ(hip_z);
    const V3 ankle = FitLine(shin).AtZ(floor_z + r.ankle_height * H);
    V3 knee = hip + r.knee_fraction * (ankle - hip);
    {
      // Refinement: the leg narrows above the knee (the thigh tapers) and below it (before the
      // calf); the knee itself, where femur and tibia meet, is the widest slice between the two
      // narrowings. Taken only when both narrowings are found within the search window.
      const int n = int(leg.points.size());
      std::vector<double> a(n);
      for (int i = 0; i < n; ++i) {
        double sum = 0;
        int c = 0;
        for (int k = std::max(0, i - 1); k <= std::min(n - 1, i + 1); ++k) sum += leg.area[k], ++c;
        a[i] = sum / c;
      }
      auto in_window = [&](int i, double lo, double hi) {
        const double dz = leg.points[i].z() - knee.z();
        return dz >= lo * H && dz <= hi * H;
      };
      int above = -1, below = -1;
      for (int i = 0; i < n; ++i) {
        if (in_window(i, 0.0, r.knee_search) && (above < 0 || a[i] < a[above])) above = i;
        if (in_window(i, -r.knee_search, 0.0) && (below < 0 || a[i] < a[below])) below = i;
      }
      double zk = knee.z();
      if (above >= 0 && below > above + 2) {
        int top = above + 1;
        for (int i = above + 1; i < below; ++i)
          if (a[i] > a[top]) top = i;
        // Centre of the plateau within 1 % of the widest slice.
        double sz = 0;
        int c = 0;
        for (int i = above + 1; i < below; ++i)
          if (a[i] >= 0.99 * a[top]) sz += leg.points[i].z(), ++c;
        const bool bulge = a[top] > 1.02 * a[above] && a[top] > 1.02 * a[below];
        if (bulge) zk = sz / c;
      }
      // The knee's slice centre at its height: the leg's own depth there.
      knee = hip + (ankle - hip) * ((zk - hip.z()) / (ankle.z() - hip.z()));
      const int v = row_of_z(zk);
      for (const RowRun& run : f.leg_rows[side])
        if (run.v == v) {
          const Slice sl = SliceOf(vol, view, v, run.u0, run.u1);
          if (sl.count) knee = V3(sl.l, sl.d, zk);
        }
    }
    // Toe: the foremost voxels of the foot.
    {
      const double sigma = side == 0 ? 1.0 : -1.0;
      const double mid_l = view.L(mid_u);
      int best_j = -1;
      const int k_top = int(std::lround((floor_z + 0.06 * H - vol.min.z()) / s));
      for (int k = 0; k <= std::min(k_top, vol.dims.z() - 1); ++k)
        for (int j = 0; j < vol.dims.y(); ++j)
          for (int i = 0; i < vol.dims.x(); ++i) {
            if (!vol.At(i, j, k)) continue;
            const double l = vol.min.x() + i * s;
            if (sigma * (l - mid_l) <= 0 || std::abs(l - ankle.x()) > 0.07 * H) continue;
            best_j = std::max(best_j, j);
          }
      if (best_j < 0) return fail("The feet could not be measured.");
      double sl = 0, sz = 0;
      int n = 0;
      const int j_lo = best_j - std::max(1, int(std::lround(0.01 / s)));
      for (int k = 0; k <= std::min(k_top, vol.dims.z() - 1); ++k)
        for (int j = std::max(0, j_lo); j <= best_j; ++j)
          for (int i = 0; i < vol.dims.x(); ++i) {
            if (!vol.At(i, j, k)) continue;
            const V3 c = vol.Centre(i, j, k);
            if (sigma * (c.x() - mid_l) <= 0 || std::abs(c.x() - ankle.x()) > 0.07 * H) continue;
            sl += c.x(), sz += c.z(), ++n;
          }
      out.toe[side] = V3(sl / n, vol.min.y() + (best_j + 0.5) * s, sz / n);
    }
    const int base = side == 0 ? int(HumanoidJoint::kLeftUpLeg) : int(HumanoidJoint::kRightUpLeg);
    out.joint[base] = hip;
    out.joint[base + 1] = knee;
    out.joint[base + 2] = ankle;
  }

  // Torso: pelvis centre between the hips; spinal joints on the way to the neck.
  const V3 pelvis = 0.5 * (out.joint[int(HumanoidJoint::kLeftUpLeg)] + out.joint[int(HumanoidJoint::kRightUpLeg)]);
  out.joint[int(HumanoidJoint::kHips)] = pelvis;
  const V3 neck = out.joint[int(HumanoidJoint::kNeck)];
  for (int which = 0; which < 2; ++which) {
    const double frac = which == 0 ? r.spine_fraction : r.chest_fraction;
    const double back = which == 0 ? r.spine_back : r.chest_back;
    const double z = pelvis.z() + frac * (neck.z() - pelvis.z());
    const Slice sl = torso_slice(z);
    if (sl.count == 0) return fail("The torso could not be measured.");
    out.joint[which == 0 ? int(HumanoidJoint::kSpine) : int(HumanoidJoint::kChest)] = V3(sl.l, sl.d - back * H, z);
  }

  // World landmarks.
  HumanoidLandmarks& w = out.world;
  for (int i = 0; i < kHumanoidJointCount; ++i) w.joint_centre[i] = vol.ToWorld(out.joint[i]);
  w.head_top = vol.ToWorld(out.head_top);
  w.left_hand_end = vol.ToWorld(out.hand_end[0]);
  w.right_hand_end = vol.ToWorld(out.hand_end[1]);
  w.left_toe = vol.ToWorld(out.toe[0]);
  w.right_toe = vol.ToWorld(out.toe[1]);
  w.forward = vol.forward;
  w.up = vol.up;
  out.ok = true;
  return out;
}

}  // namespace hullcap
