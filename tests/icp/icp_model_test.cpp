#include "icp/icp_model.h"

#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

namespace hullcap {
namespace {

// Reference: per cube of edge `spacing`, the point nearest the cube's centre (the first of equals),
// listed in ascending index order.
std::vector<int> BruteForceSubsample(const std::vector<Eigen::Vector3f>& points, double spacing) {
  std::map<std::tuple<long, long, long>, std::pair<float, int>> best;
  for (int i = 0; i < int(points.size()); ++i) {
    const Eigen::Vector3d q = points[i].cast<double>() * (1.0 / spacing);
    const Eigen::Vector3d f(std::floor(q.x()), std::floor(q.y()), std::floor(q.z()));
    const float d2 = float((q - f - Eigen::Vector3d::Constant(0.5)).squaredNorm());
    const auto key = std::make_tuple(long(f.x()), long(f.y()), long(f.z()));
    auto it = best.find(key);
    if (it == best.end() || d2 < it->second.first) best[key] = {d2, i};
  }
  std::vector<int> out;
  for (const auto& kv : best) out.push_back(kv.second.second);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SubsampleBySpacing, KeepsThePointNearestEachCubesCentre) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<Eigen::Vector3f> pts(5000);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), 2 * u(rng));
  // Duplicates: the first of equal points is the one kept.
  pts[10] = pts[4000];
  const std::vector<int> got = SubsampleBySpacing(pts, 0.05);
  EXPECT_EQ(got, BruteForceSubsample(pts, 0.05));
  EXPECT_GT(got.size(), 1000u);
}

// Points spread far apart (a bounding box of cubes too large to hold one slot each) take the same answer.
TEST(SubsampleBySpacing, FarApartClustersGiveTheSameAnswer) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  std::vector<Eigen::Vector3f> pts;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 400; ++i)
      pts.push_back(Eigen::Vector3f(u(rng) + 500.0f * c, u(rng) - 300.0f * c, u(rng) + 200.0f * c));
  const std::vector<int> got = SubsampleBySpacing(pts, 0.02);
  EXPECT_EQ(got, BruteForceSubsample(pts, 0.02));
  EXPECT_TRUE(SubsampleBySpacing({}, 0.02).empty());
}

// What Prepare computes once for every frame: the neutral pose's placements, and each joint's
// coarse grid for the default spec (another spec is not prepared: the caller computes it).
TEST(IcpModel, PreparesTheNeutralPlacementsAndTheDefaultCoarseGrids) {
  const SyntheticBody body = MakeSyntheticBody();
  const IcpModel model = IcpModel::Prepare(MakeSyntheticTemplate(body));
  const KinematicModel& km = model.kinematics();
  const std::vector<Eigen::Isometry3d> neutral = ForwardKinematics(km, NeutralPose(km));
  ASSERT_EQ(model.neutral_world_from_joint().size(), neutral.size());
  int hinges = 0;
  for (int j = 0; j < km.JointCount(); ++j) {
    EXPECT_TRUE(model.neutral_world_from_joint()[j].matrix() == neutral[j].matrix()) << km.name(j);
    const std::vector<Eigen::Matrix3d>* grid = model.PreparedCoarseRotations(j, CoarseGridSpec{});
    ASSERT_NE(grid, nullptr);
    const std::vector<Eigen::Matrix3d> fresh = CoarseRotations(km, j, CoarseGridSpec{});
    ASSERT_EQ(grid->size(), fresh.size()) << km.name(j);
    for (std::size_t k = 0; k < fresh.size(); ++k) EXPECT_TRUE((*grid)[k] == fresh[k]) << km.name(j) << " " << k;
    // A hinge keeps every direction besides its sweep; a ball joint only those within its limits.
    if (km.DofCount(j) == 1) {
      ++hinges;
      EXPECT_GT(int(fresh.size()), CoarseGridSpec{}.directions) << km.name(j);
    } else {
      EXPECT_LE(int(fresh.size()), CoarseGridSpec{}.directions) << km.name(j);
    }
  }
  EXPECT_GT(hinges, 0);
  CoarseGridSpec other;
  other.directions = 24;
  EXPECT_EQ(model.PreparedCoarseRotations(1, other), nullptr);
}

}  // namespace
}  // namespace hullcap
