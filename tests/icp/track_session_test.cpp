#include "icp/track_session.h"
#include "icp/track_stage.h"

#include "carve/hull_surface.h"
#include "carve/surface_cloud_io.h"
#include "common/input_error.h"
#include "session/occupancy_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"
#include "skeleton/template_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <random>

namespace hullcap {
namespace {

namespace fs = std::filesystem;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// The synthetic body in a pose as a voxel hull (occupied where a voxel centre is inside a segment),
// on a grid around the body.
OccupancyGrid Voxelise(const SyntheticBody& body, const BodyPose& pose, double voxel) {
  const auto wj = ForwardKinematics(body.model, pose);
  std::vector<Eigen::Isometry3d> jw;
  for (const auto& w : wj) jw.push_back(w.inverse(Eigen::Isometry));
  OccupancyGrid g;
  g.grid.voxel_size = voxel;
  g.grid.origin = pose.root_position - Eigen::Vector3d(1.0, 1.0, 1.0);
  g.grid.dims = Eigen::Vector3i(int(2.0 / voxel), int(2.0 / voxel), int(2.1 / voxel));
  g.occupied.assign(g.grid.Count(), 0);
  for (int k = 0; k < g.grid.dims.z(); ++k)
    for (int j = 0; j < g.grid.dims.y(); ++j)
      for (int i = 0; i < g.grid.dims.x(); ++i) {
        const Eigen::Vector3d c = g.grid.Centre(i, j, k);
        for (int s = 0; s < body.model.JointCount(); ++s) {
          const Eigen::Vector3d q = jw[s] * c;
          if (q.norm() > 0.6) continue;
          if (body.shapes[s].Contains(q)) {
            g.occupied[g.grid.Index(i, j, k)] = 1;
            break;
          }
        }
      }
  return g;
}

// An empty three-frame performance session in `dir` (made afresh) and the synthetic body's template
// in it; returns the template's path.
std::string MakeThreeFrameSession(const fs::path& dir, const SyntheticBody& body) {
  fs::remove_all(dir);
  SessionInfo info;
  info.kind = SessionKind::kPerformance;
  info.frame_count = 3;
  SessionWriter writer(dir.string(), info, MakeRingRig(RingRigOptions{}));
  writer.Finish();
  const std::string template_path = (dir / "template.json").string();
  SaveTemplate(MakeSyntheticTemplate(body), template_path);
  return template_path;
}

// A three-frame session: frame 0 as surface points (PLY), frame 1 as an occupancy hull (.occ), frame 2
// without a hull. Every pose file and the summary are written; the two hulls are tracked, the third
// frame is failed with a reason that names it, and the pose files read back.
TEST(TrackSession, TracksEveryFrameAndFlagsAMissingHull) {
  const fs::path dir = fs::temp_directory_path() / "hullcap_track_session_test";
  const SyntheticBody body = MakeSyntheticBody();
  const std::string template_path = MakeThreeFrameSession(dir, body);

  std::mt19937 rng(17);
  std::vector<BodyPose> truth;
  truth.push_back(RandomPose(body, RandomPoseOptions{}, rng));
  truth.push_back(truth[0]);  // the next frame: a little further on
  truth[1].root_position += Eigen::Vector3d(0.02, -0.01, 0);
  for (int i = 1; i < body.model.JointCount(); ++i)
    for (int k = 0; k < body.model.DofCount(i); ++k) truth[1].angles[i][k] += 0.04;
  ClampToLimits(body.model, &truth[1]);
  fs::create_directories(dir / "hulls");
  const TemplateSurface s0 = SampleSyntheticSurface(body, truth[0], 0.01, 5);
  SurfaceCloud cloud;
  cloud.points = s0.positions;
  cloud.normals = s0.normals;
  SaveSurfaceCloud(cloud, (dir / "hulls" / "000000_surface.ply").string());
  SaveOccupancy(Voxelise(body, truth[1], 0.01), (dir / "hulls" / "000001.occ").string());

  const TrackSessionResult r = TrackSession(dir.string(), template_path, TrackOptions{});
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.missing_hulls, 1);
  EXPECT_EQ(r.frames[0].hull, "hulls/000000_surface.ply");
  EXPECT_EQ(r.frames[1].hull, "hulls/000001.occ");
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(r.frames[f].fit.status, FitStatus::kOk) << r.frames[f].fit.Summary();
    const auto wt = ForwardKinematics(body.model, truth[f]);
    for (int i = 0; i < body.model.JointCount(); ++i) {
      const double deg = std::acos(std::min(1.0, BoneDirectionWorld(r.frames[f].fit.world_from_joint, i)
                                                    .dot(BoneDirectionWorld(wt, i)))) * kRadToDeg;
      EXPECT_LT(deg, f == 0 ? 1.0 : 3.0) << "frame " << f << " " << body.model.name(i);
    }
  }
  EXPECT_EQ(r.frames[2].fit.status, FitStatus::kFailed);
  EXPECT_NE(r.frames[2].fit.reason.find("frame 2"), std::string::npos) << r.frames[2].fit.reason;

  for (const char* f : {"000000.json", "000001.json", "000002.json", "tracking.json", "joints.csv", "angles.csv",
                        "track_options.json"})
    EXPECT_TRUE(fs::exists(dir / "tracking" / f)) << f;
  const TrackedFrame back = LoadTrackedFrame(body.model, (dir / "tracking" / "000001.json").string());
  EXPECT_EQ(back.fit.status, FitStatus::kOk);
  for (int i = 0; i < body.model.JointCount(); ++i)
    EXPECT_LT((back.fit.world_from_joint[i].translation() - r.frames[1].fit.world_from_joint[i].translation()).norm(), 1e-5);
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(dir / "tracking" / "tracking.json"));
  EXPECT_EQ(summary["format"], "hullcap-tracking/1");
  EXPECT_EQ(summary["frames_ok"], 2);
  EXPECT_EQ(summary["frames_failed"], 1);
  EXPECT_EQ(summary["frames"].size(), 3u);
  EXPECT_EQ(summary["joints"].size(), std::size_t(body.model.JointCount()));

  // Tracking from the previous frame's pose gives the same answers here.
  TrackOptions previous;
  previous.from_previous = true;
  previous.out_dir = (dir / "tracking_prev").string();
  const TrackSessionResult p = TrackSession(dir.string(), template_path, previous);
  EXPECT_TRUE(p.frames[1].fit.from_start_pose);
  for (int i = 0; i < body.model.JointCount(); ++i)
    EXPECT_LT((p.frames[1].fit.world_from_joint[i].translation() - r.frames[1].fit.world_from_joint[i].translation()).norm(),
              0.01);
  TrackOptions bad;
  bad.frame_count = 0;
  EXPECT_THROW(TrackSession(dir.string(), template_path, bad), InputError);
  fs::remove_all(dir);
}

// A frame the capture volume cut off: the carve summary names the faces the hull reaches, the
// tracker reads them with the hull and a frame that fits poorly says the performer was probably
// partly outside the volume; a frame that fits well is left as it is.
TEST(TrackStage, APoorFrameAtTheVolumesSideSaysThePerformerWasPartlyOutside) {
  const fs::path dir = fs::temp_directory_path() / "hullcap_track_cut_test";
  const SyntheticBody body = MakeSyntheticBody();
  const std::string template_path = MakeThreeFrameSession(dir, body);
  std::mt19937 rng(5);
  const BodyPose pose = RandomPose(body, RandomPoseOptions{}, rng);
  const TemplateSurface whole = SampleSyntheticSurface(body, pose, 0.01, 5);
  fs::create_directories(dir / "hulls");
  for (int f = 0; f < 3; ++f) {
    SurfaceCloud cloud;
    for (std::size_t k = 0; k < whole.positions.size(); ++k) {
      // Frame 1: everything above the root's height is missing, as if the volume ended there.
      if (f == 1 && whole.positions[k].z() > pose.root_position.z()) continue;
      cloud.points.push_back(whole.positions[k]);
      cloud.normals.push_back(whole.normals[k]);
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06d_surface.ply", f);
    SaveSurfaceCloud(cloud, (dir / "hulls" / name).string());
  }
  // The carver's summary: frames 0 and 1 reach the top of the volume, frame 2 reaches nothing.
  std::ofstream(dir / "hulls" / "carve.json")
      << R"({"format": "hullcap-carve/1", "frames": [
           {"frame": 0, "status": "touches_boundary", "touched_faces": ["+z"]},
           {"frame": 1, "status": "touches_boundary", "touched_faces": ["-x", "+z"]},
           {"frame": 2, "status": "ok", "touched_faces": []}]})";

  const TrackStage stage(std::make_shared<const Session>(Session::Open(dir.string())), template_path, TrackOptions{});
  const HullSurfaceFrame h0 = stage.ReadHull(0), h1 = stage.ReadHull(1), h2 = stage.ReadHull(2);
  EXPECT_EQ(h0.cut_faces, std::vector<std::string>({"+z"}));
  EXPECT_EQ(h1.cut_faces, std::vector<std::string>({"-x", "+z"}));
  EXPECT_TRUE(h2.cut_faces.empty());

  const TrackedFrame t0 = stage.Track(h0), t1 = stage.Track(h1), t2 = stage.Track(h2);
  EXPECT_EQ(t0.fit.status, FitStatus::kOk) << t0.fit.Summary();
  EXPECT_EQ(t0.fit.reason.find("capture volume"), std::string::npos) << t0.fit.reason;
  EXPECT_EQ(t2.fit.status, FitStatus::kOk) << t2.fit.Summary();
  ASSERT_NE(t1.fit.status, FitStatus::kOk) << "half a body should not fit well";
  EXPECT_NE(t1.fit.reason.find("the hull reaches the capture volume's -x and +z sides, so the performer was probably "
                               "partly outside the volume"),
            std::string::npos)
      << t1.fit.reason;
  // Without the carver's word the same frame says nothing about the volume.
  HullSurfaceFrame plain = h1;
  plain.cut_faces.clear();
  EXPECT_EQ(stage.Track(plain).fit.reason.find("capture volume"), std::string::npos);
  fs::remove_all(dir);
}

// The options file records every fit setting a frame's answer depends on, so a frame tracked with
// other settings is not taken as done: the recovery's among them.
TEST(TrackOptionsJson, RecordsTheRecoverySettings) {
  const TrackOptions base;
  const nlohmann::json j = nlohmann::json::parse(TrackOptionsToJson(base));
  ASSERT_TRUE(j["fit"].contains("recovery")) << j.dump();
  EXPECT_EQ(j["fit"]["recovery"]["other_solved"], base.fit.recovery.other_solved);
  EXPECT_EQ(j["fit"]["recovery"]["wide_solved"], base.fit.recovery.wide_solved);
  EXPECT_EQ(j["fit"]["recovery"]["wide_drops"].size(), base.fit.recovery.wide_drops.size());
  const auto changed = [&](void (*set)(TrackOptions*)) {
    TrackOptions o;
    set(&o);
    return TrackOptionsToJson(o) != TrackOptionsToJson(base);
  };
  EXPECT_TRUE(changed([](TrackOptions* o) { o->fit.recovery.other_solved = 4; }));
  EXPECT_TRUE(changed([](TrackOptions* o) { o->fit.recovery.wide_bases = 1; }));
  EXPECT_TRUE(changed([](TrackOptions* o) { o->fit.recovery.wide_pitches_degrees = {35}; }));
  EXPECT_FALSE(changed([](TrackOptions*) {}));
}

}  // namespace
}  // namespace hullcap
