#include "skeleton/scan/template_plausibility.h"

#include "skeleton/humanoid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hullcap {

namespace {

using V3 = Eigen::Vector3d;
using J = HumanoidJoint;

std::string Cm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f cm", 100.0 * metres);
  return buf;
}

double SegmentDistance(const V3& p, const V3& a, const V3& b) {
  const V3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// Distance from p to the nearest occupied voxel's surface (0 inside), searched up to `reach`.
double OutsideBy(const OccupancyGrid& hull, const V3& p, double reach) {
  const VoxelGrid& g = hull.grid;
  const double s = g.voxel_size;
  const V3 f = (p - g.origin) / s;
  const int ci = int(std::floor(f.x())), cj = int(std::floor(f.y())), ck = int(std::floor(f.z()));
  auto occ = [&](int i, int j, int k) { return g.Contains(i, j, k) && hull.occupied[std::size_t(g.Index(i, j, k))]; };
  if (occ(ci, cj, ck)) return 0.0;
  const int r = int(std::ceil(reach / s)) + 1;
  double best = 1e9;
  for (int k = ck - r; k <= ck + r; ++k)
    for (int j = cj - r; j <= cj + r; ++j)
      for (int i = ci - r; i <= ci + r; ++i)
        if (occ(i, j, k)) best = std::min(best, (g.Centre(i, j, k) - p).norm() - 0.5 * s);
  return std::max(0.0, best);
}

// Bones whose surfaces may meet at a joint: a segment's own, its parent's and its children's.
bool Neighbours(const KinematicModel& m, int a, int b) {
  return a == b || m.parent(a) == b || m.parent(b) == a || (m.parent(a) >= 0 && m.parent(a) == m.parent(b));
}

}  // namespace

std::string TemplatePlausibilityOptions::Check() const {
  const std::pair<double, double> bounds[] = {
      {upper_arm_min, upper_arm_max}, {forearm_min, forearm_max}, {thigh_min, thigh_max}, {shin_min, shin_max}};
  for (const auto& [lo, hi] : bounds)
    if (!(lo > 0 && hi > lo && hi < 1)) return "plausibility: bone bounds must satisfy 0 < min < max < 1 (of height).";
  if (!(max_side_difference > 0 && refuse_side_difference >= max_side_difference))
    return "plausibility: 0 < max_side_difference <= refuse_side_difference must hold.";
  if (!(refuse_outside > 0)) return "plausibility: refuse_outside must be positive.";
  if (!(max_unexplained > 0 && max_unexplained <= 1)) return "plausibility: max_unexplained must be in (0, 1].";
  return "";
}

bool TemplatePlausibility::refused() const {
  for (const PlausibilityFinding& f : findings)
    if (f.refused) return true;
  return false;
}

std::string TemplatePlausibility::RefusalReason() const {
  std::string s = "The template would not be a plausible body:";
  for (const PlausibilityFinding& f : findings)
    if (f.refused) s += " " + f.message;
  s += " Check in the scan picture that each arm hangs free of the body with the hand visible and that the "
       "performer stands still, then scan again.";
  return s;
}

TemplatePlausibility CheckTemplatePlausibility(const BodyTemplate& t, double H, const OccupancyGrid& hull,
                                               const TemplatePlausibilityOptions& o) {
  TemplatePlausibility out;
  const KinematicModel& m = t.model;
  if (m.JointCount() != kHumanoidJointCount || !(H > 0)) return out;
  auto add = [&](const char* check, const std::string& message, bool refused) {
    out.findings.push_back({check, message, refused});
  };
  struct Bone {
    J left, right;
    const char* name;
    double lo, hi;
  };
  const Bone bones[] = {{J::kLeftArm, J::kRightArm, "upper arm", o.upper_arm_min, o.upper_arm_max},
                        {J::kLeftForeArm, J::kRightForeArm, "forearm", o.forearm_min, o.forearm_max},
                        {J::kLeftUpLeg, J::kRightUpLeg, "thigh", o.thigh_min, o.thigh_max},
                        {J::kLeftLeg, J::kRightLeg, "shin", o.shin_min, o.shin_max}};
  char buf[320];
  for (const Bone& b : bones) {
    const double l = m.bone_length(int(b.left)), r = m.bone_length(int(b.right));
    for (int side = 0; side < 2; ++side) {
      const double len = side == 0 ? l : r;
      if (len < b.lo * H || len > b.hi * H) {
        std::snprintf(buf, sizeof buf, "The %s %s measures %s, outside the %s to %s of a %.2f m adult.",
                      side == 0 ? "left" : "right", b.name, Cm(len).c_str(), Cm(b.lo * H).c_str(), Cm(b.hi * H).c_str(), H);
        add("bone_bounds", buf, true);
      }
    }
    const double diff = std::abs(l - r);
    if (diff > o.max_side_difference) {
      std::snprintf(buf, sizeof buf, "The left and right %s differ by %s (left %s, right %s).", b.name, Cm(diff).c_str(),
                    Cm(l).c_str(), Cm(r).c_str());
      add("left_right", buf, diff > o.refuse_side_difference);
    }
  }
  const double s = hull.grid.voxel_size;
  for (int j = 0; j < m.JointCount(); ++j) {
    const double d = OutsideBy(hull, m.joint(j).origin, o.refuse_outside + s);
    if (d > s) {
      std::snprintf(buf, sizeof buf, "The %s joint centre lies %s outside the body.", m.name(j).c_str(),
                    d > o.refuse_outside ? ("more than " + Cm(o.refuse_outside)).c_str() : Cm(d).c_str());
      add("joint_outside_hull", buf, d > o.refuse_outside);
    }
  }
  // Surface points explained by their own bone: a point is not when it lies at its own bone's
  // typical radius or farther out, yet within another, non-neighbouring segment's typical radius of
  // that bone (inside that body part's flesh).
  std::vector<V3> end(std::size_t(m.JointCount()));
  for (int j = 0; j < m.JointCount(); ++j) end[std::size_t(j)] = m.world_from_fixed_neutral(j) * m.BoneEndLocal(j);
  std::vector<std::vector<double>> own_d(std::size_t(m.JointCount()));
  for (int n = 0; n < t.surface.size(); ++n) {
    const int seg = t.surface.segment[std::size_t(n)];
    if (seg < 0 || seg >= m.JointCount()) continue;
    own_d[std::size_t(seg)].push_back(
        SegmentDistance(t.surface.positions[std::size_t(n)].cast<double>(), m.joint(seg).origin, end[std::size_t(seg)]));
  }
  std::vector<double> radius(std::size_t(m.JointCount()), 0.0);
  for (int j = 0; j < m.JointCount(); ++j) {
    std::vector<double>& d = own_d[std::size_t(j)];
    if (d.empty()) continue;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    radius[std::size_t(j)] = d[d.size() / 2];
  }
  std::vector<int> total(std::size_t(m.JointCount()), 0), unexplained(std::size_t(m.JointCount()), 0);
  for (int n = 0; n < t.surface.size(); ++n) {
    const int seg = t.surface.segment[std::size_t(n)];
    if (seg < 0 || seg >= m.JointCount()) continue;
    const V3 p = t.surface.positions[std::size_t(n)].cast<double>();
    const double own = SegmentDistance(p, m.joint(seg).origin, end[std::size_t(seg)]);
    ++total[std::size_t(seg)];
    if (own < radius[std::size_t(seg)]) continue;
    for (int j = 0; j < m.JointCount(); ++j) {
      if (Neighbours(m, seg, j) || radius[std::size_t(j)] <= 0) continue;
      const double other = SegmentDistance(p, m.joint(j).origin, end[std::size_t(j)]);
      if (other < 0.8 * radius[std::size_t(j)] && other + 0.01 < own) {
        ++unexplained[std::size_t(seg)];
        break;
      }
    }
  }
  for (int j = 0; j < m.JointCount(); ++j) {
    if (total[std::size_t(j)] < 20) continue;
    const double frac = double(unexplained[std::size_t(j)]) / total[std::size_t(j)];
    if (frac > o.max_unexplained) {
      std::snprintf(buf, sizeof buf,
                    "%.0f %% of the %s segment's surface lies nearer another body part's bone than its own: the "
                    "segmentation may be wrong there.",
                    100 * frac, m.name(j).c_str());
      add("unexplained_surface", buf, false);
    }
  }
  return out;
}

}  // namespace hullcap
