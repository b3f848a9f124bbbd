// End to end against the simulator's truth: ChArUco boards rendered through a known 16-camera rig
// (distortion, sensor noise), calibrated from the images alone. The world frame comes from the floor
// board; recovered poses are compared with the truth without any alignment.
#include "rigs/calibration/rig_calibration.h"
#include "rigs/calibration/rig_comparison.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"
#include "session/session.h"
#include "sim/boards/calibration_session.h"
#include "tests/calibration/simulated_views.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

namespace hullcap {
namespace fs = std::filesystem;
namespace {


// 16 cameras at 1280x1024 (the studio preset's size), 40 held boards and 5 lying on the floor, rendered
// in memory with noise and detected; accuracy against the true rig in the floor board's world frame.
// (At 640x480 the same accuracy needs about twice the views: the principal point, and with it the
// rotation, is the weakest parameter; bench_calibration measures both sizes.)
TEST(RigCalibration, RecoversSimulatedRigFromRenderedBoards) {
  RingRigOptions ro;
  ro.width = 1280;
  ro.height = 1024;
  const Rig truth = MakeRingRig(ro);
  sim::CharucoBoardSpec spec;
  sim::BoardPlacementOptions po;
  po.held_count = 40;
  po.seed = 3;
  sim::BoardRenderOptions render;
  render.supersampling = 2;
  const auto placements = sim::MakeBoardPlacements(truth, spec, po);
  const auto t0 = std::chrono::steady_clock::now();
  const BoardObservations obs = testing::RenderAndDetect(truth, spec, placements, render, 11);
  const double render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The session's nominal rig gives names, sizes and the volume; its lens is not used (no distortion).
  Rig nominal = truth;
  for (Camera& cam : nominal.cameras) cam.dist = {0, 0, 0, 0, 0};
  const RigCalibrationResult r =
      CalibrateRig(nominal, testing::ToCalibrationBoard(spec), obs, testing::FloorFramesOf(placements), {});
  std::printf("render+detect %.1f s; %s (%.1f s)\n", render_s, r.Summary().c_str(), r.seconds);
  ASSERT_EQ(r.status, RigCalibrationStatus::kOk) << r.message;
  const RigDifference d = CompareRigs(r.rig, truth);
  double worst_rms = 0;
  for (std::size_t c = 0; c < d.cameras.size(); ++c) {
    const CameraDifference& cd = d.cameras[c];
    std::printf("%s: focal %.3f%%  pp %.2f px  rot %.3f deg  centre %.1f mm  rms %.3f px  views %d corners %d cover %.2f\n",
                cd.name.c_str(), 100 * cd.focal_rel, cd.principal_px, cd.rotation_deg, 1000 * cd.centre_m,
                r.cameras[c].rms_px, r.cameras[c].views_used, r.cameras[c].corners_used, r.cameras[c].coverage);
    worst_rms = std::max(worst_rms, r.cameras[c].rms_px);
  }
  std::printf("%s, camera RMS %.3f px\n", d.Summary().c_str(), worst_rms);
  EXPECT_LT(d.worst.focal_rel, 0.005);
  EXPECT_LT(d.worst.principal_px, 2.0);
  EXPECT_LT(d.worst.rotation_deg, 0.1);
  EXPECT_LT(d.worst.centre_m, 0.005);
  EXPECT_LT(worst_rms, 0.5);
  for (const CameraCalibrationReport& c : r.cameras) EXPECT_GT(c.coverage, 0.25) << c.name;
}

// The session path end to end: written by the simulator, opened, detected from PNG files, calibrated.
TEST(RigCalibration, CalibratesAWrittenSession) {
  const std::string dir = (fs::temp_directory_path() / ("hullcap_calib_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  RingRigOptions ro;
  ro.width = 640;
  ro.height = 480;
  sim::CalibrationSessionOptions so;
  so.out_dir = dir;
  so.rig = MakeRingRig(ro);
  so.placements.held_count = 24;
  so.render.supersampling = 2;
  const sim::CalibrationSessionResult written = sim::SimulateCalibrationSession(so);
  EXPECT_EQ(written.frames, 29);
  const Session session = Session::Open(dir);
  EXPECT_EQ(SessionFloorFrame(session), 0);
  EXPECT_EQ(SessionFloorFrames(session).size(), 5u);
  EXPECT_EQ(SessionCalibrationBoard(session).squares_x, so.board.squares_x);
  std::vector<std::string> messages;
  const RigCalibrationResult r = CalibrateSession(session, {}, [&](const std::string& s) { messages.push_back(s); });
  ASSERT_EQ(r.status, RigCalibrationStatus::kOk) << r.message;
  EXPECT_FALSE(messages.empty());
  // The session's rig.json is nominal (perturbed); the result must be far closer to the truth.
  const RigDifference nominal = CompareRigs(session.rig(), so.rig);
  const RigDifference calibrated = CompareRigs(r.rig, so.rig);
  std::printf("nominal: %s\ncalibrated: %s\n", nominal.Summary().c_str(), calibrated.Summary().c_str());
  EXPECT_LT(calibrated.worst.centre_m, 0.2 * nominal.worst.centre_m);
  EXPECT_LT(calibrated.worst.rotation_deg, 1.0);
  const std::string report = CalibrationReportToJson(r);
  EXPECT_NE(report.find("\"status\": \"ok\""), std::string::npos);
  EXPECT_NE(report.find("coverage_cells"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap
