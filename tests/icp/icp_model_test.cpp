#include "icp/icp_model.h"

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

}  // namespace
}  // namespace hullcap
