// Calibration outcomes an operator must be told about, on exact synthetic observations (true corners
// projected through a known rig, small noise): a camera that never saw the board, a rig that falls apart
// into groups, no floor board. And the pose graph + adjustment recovering the rig from exact data.
#include "rigs/calibration/pose_graph.h"
#include "rigs/calibration/rig_calibration.h"
#include "rigs/ring_rig.h"
#include "sim/boards/board_placements.h"
#include "tests/calibration/simulated_views.h"

#include <gtest/gtest.h>

#include <random>

namespace hullcap {
namespace {

struct Scene {
  Rig truth;
  sim::CharucoBoardSpec spec;
  CalibrationBoard board;
  std::vector<sim::BoardPlacement> placements;
};

Scene MakeScene(int held, std::uint64_t seed) {
  Scene s;
  RingRigOptions ro;
  ro.width = 640;
  ro.height = 480;
  s.truth = MakeRingRig(ro);
  s.board = testing::ToCalibrationBoard(s.spec);
  sim::BoardPlacementOptions po;
  po.held_count = held;
  po.seed = seed;
  po.reach = 1.2;
  s.placements = sim::MakeBoardPlacements(s.truth, s.spec, po);
  return s;
}

// Corners the camera sees on the printed face, projected exactly, plus Gaussian noise.
BoardObservations Project(const Scene& s, double noise_px, const std::function<bool(int cam, int frame)>& keep) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, noise_px);
  BoardObservations obs;
  obs.views.assign(s.truth.cameras.size(), std::vector<BoardDetection>(s.placements.size()));
  for (int c = 0; c < s.truth.CameraCount(); ++c) {
    const Camera& cam = s.truth.cameras[c];
    for (std::size_t f = 0; f < s.placements.size(); ++f) {
      if (!keep(c, int(f))) continue;
      const Eigen::Isometry3d& T = s.placements[f].world_from_board;
      const Eigen::Vector3d normal_cam = cam.cam_from_world_R * T.linear().col(2);
      const Eigen::Vector3d centre_cam = cam.ToCamera(T * s.spec.Centre());
      if (normal_cam.dot(centre_cam.normalized()) < 0.35) continue;  // back side or too oblique
      BoardDetection d;
      for (int id = 0; id < s.spec.CornerCount(); ++id) {
        Eigen::Vector2d uv;
        if (!cam.Project(T * s.spec.CornerPosition(id), &uv) || !cam.InImage(uv)) continue;
        d.ids.push_back(id);
        d.corners.push_back(uv + Eigen::Vector2d(noise(rng), noise(rng)));
      }
      if (d.size() >= 6) obs.views[c][f] = d;
    }
  }
  return obs;
}

Rig Nominal(const Rig& truth) {
  Rig r = truth;
  for (Camera& c : r.cameras) c.dist = {0, 0, 0, 0, 0};
  return r;
}

TEST(CalibrationFailures, ExactObservationsGiveTheTrueRig) {
  const Scene s = MakeScene(60, 2);
  const BoardObservations obs = Project(s, 0.05, [](int, int) { return true; });
  const RigCalibrationResult r = CalibrateRig(Nominal(s.truth), s.board, obs, testing::FloorFramesOf(s.placements), {});
  ASSERT_EQ(r.status, RigCalibrationStatus::kOk) << r.message;
  for (int c = 0; c < s.truth.CameraCount(); ++c) {
    const Camera& t = s.truth.cameras[c];
    const Camera& e = r.rig.cameras[c];
    EXPECT_NEAR(e.fx(), t.fx(), 0.002 * t.fx()) << t.name;
    EXPECT_NEAR((e.Centre() - t.Centre()).norm(), 0.0, 0.003) << t.name;
    EXPECT_LT(Eigen::AngleAxisd(e.cam_from_world_R * t.cam_from_world_R.transpose()).angle() * 180 / 3.14159265, 0.1)
        << t.name;
  }
  EXPECT_LT(r.rms_px, 0.1);
}

TEST(CalibrationFailures, CameraThatNeverSawTheBoardIsNamed) {
  const Scene s = MakeScene(40, 2);
  const BoardObservations obs = Project(s, 0.05, [](int c, int) { return c != 5; });
  const RigCalibrationResult r = CalibrateRig(Nominal(s.truth), s.board, obs, testing::FloorFramesOf(s.placements), {});
  EXPECT_EQ(r.status, RigCalibrationStatus::kCameraWithoutBoard);
  EXPECT_NE(r.message.find("cam05"), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("cam04"), std::string::npos) << r.message;
  EXPECT_TRUE(r.rig.cameras.empty());
}

TEST(CalibrationFailures, RigThatFallsApartNamesTheGroupsAndWhatToFilm) {
  const Scene s = MakeScene(40, 2);
  // Cameras 0..7 (lower ring) only see even frames, cameras 8..15 (upper ring) only odd frames and the
  // floor frame 0: no board placement is seen by both rings.
  const BoardObservations obs = Project(s, 0.05, [](int c, int f) { return c < 8 ? (f % 2 == 0 && f > 0) : (f % 2 == 1 || f == 0); });
  const RigCalibrationResult r = CalibrateRig(Nominal(s.truth), s.board, obs, testing::FloorFramesOf(s.placements), {});
  ASSERT_EQ(r.status, RigCalibrationStatus::kDisconnected) << r.message;
  ASSERT_EQ(r.camera_groups.size(), 2u);
  for (const auto& g : r.camera_groups) {
    ASSERT_EQ(g.size(), 8u);
    const bool lower = g[0] < "cam08";
    for (const std::string& name : g) EXPECT_EQ(name < "cam08", lower) << name;
  }
  EXPECT_NE(r.message.find("sees the floor board"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("film the board held between"), std::string::npos) << r.message;
}

TEST(CalibrationFailures, NoFloorBoardIsReported) {
  const Scene s = MakeScene(30, 2);
  const BoardObservations obs = Project(s, 0.05, [](int, int f) { return f != 0; });
  const RigCalibrationResult r = CalibrateRig(Nominal(s.truth), s.board, obs, testing::FloorFramesOf(s.placements), {});
  EXPECT_EQ(r.status, RigCalibrationStatus::kNoFloorBoard);
  EXPECT_NE(r.message.find("floor"), std::string::npos);
}

TEST(PoseGraph, GroupsFollowSharedViews) {
  // Cameras 0-1 share frame 0, cameras 2-3 share frame 1, camera 4 sees nothing.
  std::vector<ViewPose> views;
  for (auto [c, f] : std::vector<std::pair<int, int>>{{0, 0}, {1, 0}, {2, 1}, {3, 1}}) {
    ViewPose v;
    v.camera = c, v.frame = f, v.corners = 10;
    v.cam_from_board.translation() = Eigen::Vector3d(0, 0, 3);
    views.push_back(v);
  }
  const PoseGraphResult g = InitialPoses(5, 2, views, 0, Eigen::Isometry3d::Identity());
  ASSERT_EQ(g.camera_groups.size(), 3u);
  EXPECT_EQ(g.camera_groups[0].size(), 2u);
  EXPECT_EQ(g.camera_groups[2], std::vector<int>{4});
  EXPECT_FALSE(g.Connected());
  EXPECT_TRUE(g.cam_from_world[0].has_value());
  EXPECT_TRUE(g.cam_from_world[1].has_value());
  EXPECT_FALSE(g.cam_from_world[2].has_value());
  // Chaining: camera 0 is 3 m in front of the board at the world origin.
  EXPECT_NEAR((g.cam_from_world[0]->translation() - Eigen::Vector3d(0, 0, 3)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace hullcap
