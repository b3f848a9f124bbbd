#include "skeleton/scan/scan_joints.h"

#include <Eigen/Eigenvalues>

#include <cstdint>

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


}  // namespace

std::string ScanJointRatios::Check() const {
  for (double r : {shoulder_below_top, head_joint_below_top, neck_below_top, spine_fraction, chest_fraction,
                   upper_arm_fraction, forearm_fraction, hand_fraction, knee_fraction, ankle_height})
    if (!(r > 0 && r < 1)) return "every joint ratio must be a fraction in (0, 1).";
  if (!(axis_band > 0 && axis_band <= 0.05)) return "axis_band must be in (0, 0.05] metres.";
  if (!(axis_skip_root >= 0 && axis_skip_tip >= 0 && bend_exclude >= 0)) return "axis skips must not be negative.";
  if (!(bend_min_deg >= 0 && bend_full_deg > bend_min_deg && bend_full_deg < 180))
    return "0 <= bend_min_deg < bend_full_deg < 180 must hold.";
  if (!(spine_fraction < chest_fraction)) return "spine_fraction must be below chest_fraction.";
  if (!(head_joint_below_top < neck_below_top && neck_below_top < shoulder_below_top))
    return "head_joint_below_top < neck_below_top < shoulder_below_top must hold.";
  if (!std::isfinite(hip_above_crotch_base) || !(hip_above_crotch_width >= 0)) return "hip ratios must be finite, width >= 0.";
  if (!(hip_half_separation > 0 && hip_half_separation < 1))
    return "hip_half_separation must be a fraction in (0, 1) of the pelvis's half breadth.";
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

  // Arms, measured in 3D: the arm's voxels (below) have a geodesic centreline from the shoulder to
  // the hand tip in whatever direction the forearm points. A bent elbow is where that centreline is
  // best explained by two lines; a straight arm is split by the population's proportions of its own
  // measured length.
  for (int side = 0; side < 2; ++side) {
    const char* name = side == 0 ? "left" : "right";
    // Every arm row of the frontal view has voxels (the view is their projection).
    if (f.arm_rows[side].size() < 6) return fail(std::string("The ") + name + " arm is too short.");
    const double sigma = side == 0 ? 1.0 : -1.0;
    const double pit_u = f.armpit[side].x();
    const int pit_v = int(std::lround(f.armpit[side].y() + 0.5));
    // Columns of the frontal view that are not the arm: medial of the arm-torso gap below the
    // armpit (and of its last row further down), medial of the armpit above it. The arm is every
    // body voxel connected to the arm's runs below the armpit without entering those columns, so
    // a forearm pointing forward (a separate run of its rows, or none) stays with the arm.
    const int nx = vol.dims.x(), ny = vol.dims.y(), nz = vol.dims.z();
    std::vector<int> medial_limit(std::size_t(view.rows()), 0);  // arm columns: sigma * (u - limit) > 0
    {
      const std::vector<RowRun>& gap = f.arm_gap[side];
      double last = pit_u;
      for (int v = 0; v < view.rows(); ++v) {
        double limit = pit_u + sigma * 0.5;
        if (v >= pit_v) {
          for (const RowRun& g : gap)
            if (g.v == v) last = side == 0 ? g.u1 : g.u0;
          limit = last;
        }
        medial_limit[std::size_t(v)] = int(std::lround(limit));
      }
    }
    auto arm_column = [&](int u, int v) {
      return v >= 0 && v < view.rows() && sigma * (u - medial_limit[std::size_t(v)]) > 0;
    };
    std::vector<std::uint8_t> member(vol.occupied.size(), 0);
    std::vector<Eigen::Vector3i> stack;
    auto idx_of = [&](int i, int j, int k) { return std::size_t(i) + std::size_t(nx) * (j + std::size_t(ny) * k); };
    const int seed_rows = std::max(2, int(std::lround(0.04 / s)));
    for (const RowRun& run : f.arm_rows[side]) {
      if (run.v > pit_v + seed_rows) continue;
      const int k = nz - 1 - run.v;
      if (k < 0 || k >= nz) continue;
      for (int u = std::max(0, run.u0); u <= std::min(nx - 1, run.u1); ++u)
        for (int j = 0; j < ny; ++j)
          if (vol.occupied[idx_of(u, j, k)] && !member[idx_of(u, j, k)]) {
            member[idx_of(u, j, k)] = 1;
            stack.push_back({u, j, k});
          }
    }
    while (!stack.empty()) {
      const Eigen::Vector3i p = stack.back();
      stack.pop_back();
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int i = p.x() + dx, j = p.y() + dy, k = p.z() + dz;
            if (!vol.Inside(i, j, k) || !vol.occupied[idx_of(i, j, k)] || member[idx_of(i, j, k)]) continue;
            if (!arm_column(i, nz - 1 - k)) continue;
            member[idx_of(i, j, k)] = 1;
            stack.push_back({i, j, k});
          }
    }
    // Above the armpit the arm meets the shoulder: only there may the axis start.
    for (int k = std::max(0, nz - pit_v); k < nz; ++k)  // rows v = nz - 1 - k above the armpit
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
          if (member[idx_of(i, j, k)]) member[idx_of(i, j, k)] = 2;
    ArmAxis& ax = out.arm_axis[side];
    ax.axis = TraceLimbAxis(vol, member, r.axis_band);
    // Short arms are left to the plausibility checks, which name the bones; only an arm that is not
    // there at all stops here.
    if (!ax.axis.ok || ax.axis.length < 0.12 * H)
      return fail(std::string("The ") + name +
                  " arm could not be traced from the shoulder to the hand in the hull. Check that the arm and "
                  "hand are inside the capture volume and seen by the cameras, then scan again.");
    const std::vector<V3>& c = ax.axis.centre;
    int first = 0, last = int(c.size());
    while (first < last && ax.axis.distance[first] < r.axis_skip_root) ++first;
    while (last > first && ax.axis.distance[last - 1] > ax.axis.length - r.axis_skip_tip) --last;
    ax.bend = FindLimbBend(c, first, last, 4, r.bend_exclude);
    const AxisLine whole = FitAxisLine(c, first, last);
    ax.bent_weight = !ax.bend.found ? 0.0
                                    : std::clamp((ax.bend.angle_deg - r.bend_min_deg) / (r.bend_full_deg - r.bend_min_deg),
                                                 0.0, 1.0);
    const AxisLine& upper_line = ax.bent_weight > 0 ? ax.bend.proximal : whole;
    // Shoulder centre: on the upper arm's axis, where it passes nearest (seen from the front) the
    // point at the shoulder joints' height below the head top and half their separation from the
    // midline. A hanging arm's axis fixes the lateral place and the height picks the point; a raised
    // arm's axis fixes the height and the separation picks the point.
    const double z_gh = top_z - r.shoulder_below_top * H;
    const double l_gh = out.joint[int(HumanoidJoint::kNeck)].x() + sigma * r.shoulder_half_separation * H;
    const Eigen::Vector2d dir2(upper_line.direction.x(), upper_line.direction.z());
    const double t = dir2.squaredNorm() > 1e-9
                         ? (Eigen::Vector2d(l_gh, z_gh) - Eigen::Vector2d(upper_line.point.x(), upper_line.point.z())).dot(dir2) /
                               dir2.squaredNorm()
                         : 0.0;
    const V3 gh = upper_line.point + t * upper_line.direction;
    const V3 tip = ax.axis.tip;
    // Straight: the arm's own length split by the mean proportions (shoulder-elbow-wrist-hand tip).
    const double chain = r.upper_arm_fraction + r.forearm_fraction + r.hand_fraction;
    const V3 wrist_straight = gh + (tip - gh) * ((r.upper_arm_fraction + r.forearm_fraction) / chain);
    const V3 elbow_straight = gh + (tip - gh) * (r.upper_arm_fraction / chain);
    // Bent: the elbow where the two lines meet; the wrist on the distal line, the hand's share of
    // the elbow-to-tip length back from the tip.
    V3 elbow = elbow_straight, wrist = wrist_straight;
    if (ax.bent_weight > 0) {
      const V3 elbow_bent = ax.bend.joint;
      const V3 wrist_bent =
          tip + (elbow_bent - tip) * (r.hand_fraction / (r.forearm_fraction + r.hand_fraction));
      elbow = elbow_straight + ax.bent_weight * (elbow_bent - elbow_straight);
      wrist = wrist_straight + ax.bent_weight * (wrist_bent - wrist_straight);
    }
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
    out.pelvis_centre_l = view.L(0.5 * (u0 + u1));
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
    // The hip joint centre lies on the thigh's line in depth and height, but medial of the thigh's
    // flesh (the femoral neck angles the shaft outward): across, it is placed from the pelvis's
    // breadth.
    V3 hip = FitAxisLine(thigh, 0, int(thigh.size())).AtZ(hip_z);
    hip.x() = out.pelvis_centre_l + (side == 0 ? 1.0 : -1.0) * r.hip_half_separation * out.pelvis_half_width;
    const V3 ankle = FitAxisLine(shin, 0, int(shin.size())).AtZ(floor_z + r.ankle_height * H);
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
