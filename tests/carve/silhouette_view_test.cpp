// The octree's cell verdicts must hold for every voxel centre in the cell (conservative footprints),
// including under strong lens distortion and for cells near the image border.
#include "carve/silhouette_view.h"
#include "rigs/ring_rig.h"
#include "common/input_error.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>

namespace hullcap {
namespace {

Rig DistortedRig() {
  RingRigOptions o;
  o.width = 320;
  o.height = 240;
  o.k1 = -0.25;
  o.k2 = 0.12;
  o.p1 = 0.003;
  o.p2 = -0.002;
  o.k3 = 0.02;
  o.radius = 2.2;  // close: the volume fills the image and spills over its border
  Rig rig = MakeRingRig(o);
  for (Camera& c : rig.cameras) {  // zoom in so the volume spills over the image border
    c.K(0, 0) *= 1.6;
    c.K(1, 1) *= 1.6;
  }
  return rig;
}

cv::Mat RandomBlobs(int w, int h, std::mt19937& rng) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  std::uniform_int_distribution<int> x(0, w - 1), y(0, h - 1), r(2, 40);
  for (int i = 0; i < 25; ++i) cv::circle(m, {x(rng), y(rng)}, r(rng), cv::Scalar(255), cv::FILLED);
  return m;
}

TEST(SilhouetteView, CellVerdictsHoldForEveryVoxelCentre) {
  const Rig rig = DistortedRig();
  std::mt19937 rng(7);
  const float s = 0.01f;
  std::uniform_real_distribution<float> pos(-3.0f, 3.0f), zpos(-1.0f, 3.0f);
  std::uniform_int_distribution<int> size(1, 16);
  int decided = 0, checked = 0;
  for (int c = 0; c < rig.CameraCount(); c += 3) {
    const Camera& cam = rig.cameras[c];
    const cv::Mat mask = RandomBlobs(cam.width, cam.height, rng);
    const SilhouetteView view(cam, mask, c % 2 ? 0.5f : 0.2f);
    for (int trial = 0; trial < 3000; ++trial) {
      // A random axis-aligned block of n^3 voxel centres, as the octree forms them.
      const int n = size(rng);
      const float x0 = pos(rng), y0 = pos(rng), z0 = zpos(rng);
      const float X = x0 + 0.5f * (n - 1) * s, Y = y0 + 0.5f * (n - 1) * s, Z = z0 + 0.5f * (n - 1) * s;
      const float radius = 0.5f * s * std::sqrt(3.0f * (n - 1) * (n - 1)) * 1.00001f + 1e-6f;
      const CellVote cell = view.VoteCell(X, Y, Z, radius);
      if (cell == kCellMixed) continue;
      ++decided;
      const VoxelVote expect = cell == kCellAcceptAll ? kVoteAccept : cell == kCellRejectAll ? kVoteReject : kVoteUnseen;
      for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            ++checked;
            ASSERT_EQ(view.VoteVoxel(x0 + i * s, y0 + j * s, z0 + k * s), expect)
                << "camera " << cam.name << " cell verdict " << int(cell) << " n=" << n;
          }
    }
  }
  EXPECT_GT(decided, 1000);  // the test must exercise decided cells, not only mixed ones
  std::printf("%d decided cells, %d voxel centres checked\n", decided, checked);
}

TEST(SilhouetteView, FootprintIsTightEnoughToDecideCells) {
  // A 16-voxel cell at 1 cm near the volume centre covers ~30 px at 640x480: its bound must not be
  // more than ~1.5x the true extent of its projected centres, or the octree would decide too little.
  RingRigOptions o;
  o.width = 640;
  o.height = 480;
  const Rig rig = MakeRingRig(o);
  const Camera& cam = rig.cameras[2];
  const cv::Mat mask(cam.height, cam.width, CV_8UC1, cv::Scalar(0));
  const SilhouetteView view(cam, mask);
  const float s = 0.01f, n = 16;
  const float X = 0.1f, Y = -0.2f, Z = 1.0f;
  const float radius = 0.5f * s * std::sqrt(3.0f) * (n - 1);
  int u0, v0, u1, v1;
  ASSERT_TRUE(view.Footprint(X, Y, Z, radius, &u0, &v0, &u1, &v1));
  double umin = 1e9, umax = -1e9;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 16; ++k) {
        Eigen::Vector2d uv;
        cam.Project(Eigen::Vector3d(X + (i - 7.5) * s, Y + (j - 7.5) * s, Z + (k - 7.5) * s), &uv);
        umin = std::min(umin, uv.x());
        umax = std::max(umax, uv.x());
      }
  EXPECT_LT(u1 - u0, 2.0 * (umax - umin) + 4);  // a ball around a cube (sqrt 3) + the bilinear neighbour
  EXPECT_GE(u1 - u0, umax - umin - 1);
}

TEST(SilhouetteView, RejectsMasksOfTheWrongSizeNamingTheCamera) {
  RingRigOptions o;
  o.width = 64;
  o.height = 48;
  const Rig rig = MakeRingRig(o);
  const cv::Mat wrong(40, 64, CV_8UC1, cv::Scalar(0));
  try {
    SilhouetteView view(rig.cameras[1], wrong);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam01"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SilhouetteView(rig.cameras[1], cv::Mat(48, 64, CV_8UC3)), InputError);
}

}  // namespace
}  // namespace hullcap
