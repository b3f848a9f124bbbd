#include "icp/point_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace hullcap {
namespace {

// The tree against brute force: nearest with and without an exclusion mask, and radius queries.
TEST(PointTree, AgreesWithBruteForce) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Eigen::Vector3f> pts(3000);
  for (auto& p : pts) p = Eigen::Vector3f(u(rng), u(rng), u(rng));
  std::vector<std::uint8_t> excluded(pts.size());
  for (auto& e : excluded) e = (rng() % 3) == 0;
  const PointTree tree(pts);
  ASSERT_EQ(tree.size(), 3000);
  for (int t = 0; t < 500; ++t) {
    const Eigen::Vector3f q(u(rng) * 1.2f, u(rng) * 1.2f, u(rng) * 1.2f);
    const float gate = 0.05f + 0.3f * (t % 4);
    for (const std::uint8_t* mask : std::vector<const std::uint8_t*>{nullptr, excluded.data()}) {
      int best = -1;
      float best_d2 = gate * gate;
      for (int i = 0; i < int(pts.size()); ++i) {
        if (mask && mask[i]) continue;
        const float d2 = (pts[i] - q).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best = i;
        }
      }
      float d2 = -1;
      const int got = tree.Nearest(q, gate, &d2, mask);
      EXPECT_EQ(got, best);
      if (best >= 0) {
        EXPECT_FLOAT_EQ(d2, best_d2);
      }
    }
    std::vector<int> within;
    tree.Within(q, gate, &within);
    std::sort(within.begin(), within.end());
    std::vector<int> expect;
    for (int i = 0; i < int(pts.size()); ++i)
      if ((pts[i] - q).squaredNorm() < gate * gate) expect.push_back(i);
    EXPECT_EQ(within, expect);
  }
}

TEST(PointTree, EmptyTreeFindsNothing) {
  const PointTree empty;
  float d2;
  EXPECT_EQ(empty.Nearest(Eigen::Vector3f::Zero(), 1.0f, &d2), -1);
  const PointTree none(std::vector<Eigen::Vector3f>{});
  EXPECT_EQ(none.Nearest(Eigen::Vector3f::Zero(), 1.0f, &d2), -1);
  std::vector<int> w;
  none.Within(Eigen::Vector3f::Zero(), 1.0f, &w);
  EXPECT_TRUE(w.empty());
}

}  // namespace
}  // namespace hullcap
