// The 3D limb axis on voxel capsules (independent of the simulator): a "trunk" block with a limb
// attached, straight or bent at a known corner in any direction; the geodesic centreline reaches
// the limb's tip, the bend is found where the two capsules meet and at their angle.
#include "skeleton/scan/limb_axis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace hullcap {
namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

double SegDist(const V3& p, const V3& a, const V3& b) {
  const V3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// A 5 mm volume with a trunk block (x < 0) and a limb from `root` (inside the trunk's face) to
// `joint` and on to `tip`, radius r. member = the limb's voxels outside the trunk.
struct Scene {
  CanonicalVolume vol;
  std::vector<std::uint8_t> member;
};

Scene MakeScene(const V3& root, const V3& joint, const V3& tip, double r) {
  Scene s;
  s.vol.spacing = 0.005;
  s.vol.min = V3(-0.10, -0.40, -0.40);
  s.vol.dims = Eigen::Vector3i(140, 160, 160);
  s.vol.occupied.assign(std::size_t(s.vol.dims.prod()), 0);
  s.member.assign(s.vol.occupied.size(), 0);
  for (int k = 0; k < s.vol.dims.z(); ++k)
    for (int j = 0; j < s.vol.dims.y(); ++j)
      for (int i = 0; i < s.vol.dims.x(); ++i) {
        const V3 c = s.vol.Centre(i, j, k);
        const std::size_t idx = std::size_t(i) + std::size_t(s.vol.dims.x()) * (j + std::size_t(s.vol.dims.y()) * k);
        const bool trunk = c.x() < 0 && std::abs(c.y()) < 0.12 && std::abs(c.z()) < 0.15;
        const bool limb = SegDist(c, root, joint) <= r || SegDist(c, joint, tip) <= r;
        if (trunk || limb) s.vol.occupied[idx] = 1;
        if (limb && !trunk) s.member[idx] = c.x() < 0.05 ? 2 : 1;
      }
  return s;
}

int FirstBeyond(const LimbAxis& a, double d) {
  int i = 0;
  while (i < int(a.distance.size()) && a.distance[i] < d) ++i;
  return i;
}

TEST(LimbAxisTest, StraightLimbHasNoBendAndReachesItsTip) {
  const V3 root(-0.02, 0, 0), tip(0.50, 0, -0.10);
  const Scene s = MakeScene(root, 0.5 * (root + tip), tip, 0.03);
  const LimbAxis a = TraceLimbAxis(s.vol, s.member);
  ASSERT_TRUE(a.ok);
  EXPECT_LT((a.tip - tip).norm(), 0.04);
  // Geodesic length from the trunk's face (x = 0) to the tip's cap.
  const double straight = (tip - V3(0, 0, -0.10 * 0.02 / 0.52)).norm() + 0.03;
  EXPECT_NEAR(a.length, straight, 0.03);
  const LimbBend b = FindLimbBend(a.centre, FirstBeyond(a, 0.04), int(a.centre.size()) - 2, 4, 0.03);
  ASSERT_TRUE(b.found);
  EXPECT_LT(b.angle_deg, 8.0);
}

// A limb bent at `joint` by angle_deg, the distal part turned about the proximal axis by
// roll_deg: the bend's angle and the joint are recovered whatever the bend's direction.
void ExpectBend(double angle_deg, double roll_deg) {
  const V3 root(-0.02, 0, 0), joint(0.28, 0, 0);
  const double a = angle_deg * kPi / 180, q = roll_deg * kPi / 180;
  const V3 dir(std::cos(a), std::sin(a) * std::cos(q), std::sin(a) * std::sin(q));
  const V3 tip = joint + 0.26 * dir;
  const Scene s = MakeScene(root, joint, tip, 0.03);
  const LimbAxis ax = TraceLimbAxis(s.vol, s.member);
  ASSERT_TRUE(ax.ok);
  EXPECT_LT((ax.tip - tip).norm(), 0.045) << angle_deg << " deg, roll " << roll_deg;
  const LimbBend b = FindLimbBend(ax.centre, FirstBeyond(ax, 0.04), int(ax.centre.size()) - 2, 4, 0.03);
  ASSERT_TRUE(b.found);
  EXPECT_NEAR(b.angle_deg, angle_deg, 7.0) << "roll " << roll_deg;
  EXPECT_LT((b.joint - joint).norm(), 0.015) << angle_deg << " deg, roll " << roll_deg;
}

TEST(LimbAxisTest, BentLimbJointAtTheCornerInEveryDirection) {
  for (double roll : {0.0, 90.0, 180.0, 270.0, 45.0}) {
    ExpectBend(90, roll);
    ExpectBend(50, roll);
  }
}

TEST(LimbAxisTest, FitAxisLineRmsAndDirection) {
  std::vector<V3> p;
  for (int i = 0; i < 10; ++i) p.push_back(V3(0.1 * (i / 2), (i % 2 ? 0.01 : -0.01), 0));
  const AxisLine l = FitAxisLine(p, 0, 10);
  EXPECT_GT(l.direction.x(), 0.99);
  EXPECT_NEAR(l.rms, 0.01, 1e-3);
  EXPECT_LT((l.Nearest(V3(0.3, 1, 0)) - V3(0.3, 0, 0)).norm(), 1e-6);
}

TEST(LimbAxisTest, EmptyLimbIsNotOk) {
  CanonicalVolume vol;
  vol.dims = Eigen::Vector3i(4, 4, 4);
  vol.occupied.assign(64, 1);
  EXPECT_FALSE(TraceLimbAxis(vol, std::vector<std::uint8_t>(64, 0)).ok);
}

}  // namespace
}  // namespace hullcap
