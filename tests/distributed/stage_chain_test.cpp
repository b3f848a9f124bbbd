// The stage interface (session/frame_stage.h): key, carve and track chained in memory (a frameset
// -> silhouettes -> hull -> pose, nothing written) give exactly what the same stages give through
// the session's files under the frame runner (`hullcap key`, `carve`, `track`).
#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "carve/hull_surface.h"
#include "icp/track_stage.h"
#include "rigs/ring_rig.h"
#include "session/occupancy_io.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "sim/occupancy.h"
#include "sim/simulate.h"
#include "skeleton/template_io.h"
#include "studio_app/distributed/stage_task.h"
#include "tests/bench/icp_bench_support.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace hullcap {
namespace {
namespace fs = std::filesystem;

class StageChainTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("hullcap_stage_chain_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    template_path_ = new std::string((*dir_ / "template.json").string());
    SaveTemplate(bench::DefaultScanTruthTemplate(), *template_path_);

    RingRigOptions ro;
    ro.width = 320;
    ro.height = 240;
    ro.cameras_per_ring = 4;
    ro.name = "ring8_320x240";
    sim::SimulateOptions so;
    so.out_dir = (*dir_ / "take").string();
    so.rig = MakeRingRig(ro);
    so.motion = sim::Motion::kGestures;
    so.first_frame = 10;
    so.frame_count = 3;
    so.clean_plate_frames = 4;
    so.truth_voxel_size = 0.01;
    sim::Simulate(so);
    session_ = new std::shared_ptr<const Session>(std::make_shared<const Session>(Session::Open(so.out_dir)));
  }
  static void TearDownTestSuite() {
    if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(*dir_);
    delete session_;
    delete template_path_;
    delete dir_;
  }
  static fs::path* dir_;
  static std::string* template_path_;
  static std::shared_ptr<const Session>* session_;
};
fs::path* StageChainTest::dir_ = nullptr;
std::string* StageChainTest::template_path_ = nullptr;
std::shared_ptr<const Session>* StageChainTest::session_ = nullptr;

// Runs a stage as the commands do: the frame runner in this process, then the stage's summary.
void RunThroughFiles(const std::shared_ptr<FrameStage>& stage) {
  distributed::RunOptions ro;
  ro.mpi = distributed::MpiMode::kOff;
  ro.progress_seconds = 0;
  const distributed::RunSummary r = distributed::RunFrames(distributed::StageTask(stage), stage->frames(), ro);
  ASSERT_TRUE(r.complete()) << r.Summary();
}

TEST_F(StageChainTest, InMemoryChainEqualsTheFilePath) {
  const std::shared_ptr<const Session>& session = *session_;
  const SessionLayout layout(session->dir());
  SessionCarveOptions co;
  co.carve.voxel_size = 0.01;

  // The file path: each stage reads what the one before wrote.
  auto key_files = std::make_shared<keying::KeyStage>(session, keying::KeySessionOptions{});
  RunThroughFiles(key_files);
  auto carve_files = std::make_shared<CarveStage>(session, co);
  RunThroughFiles(carve_files);
  auto track_files = std::make_shared<TrackStage>(session, *template_path_, TrackOptions{});
  RunThroughFiles(track_files);
  const TrackSessionResult& tracked = track_files->result();
  ASSERT_EQ(tracked.frames.size(), 3u);

  // The same stages built for memory write nothing.
  const keying::KeyStage key(session, keying::KeySessionOptions{}, nullptr, nullptr, StageIo::kMemory);
  const CarveStage carve(session, co, StageIo::kMemory);
  const TrackStage track(session, *template_path_, TrackOptions{}, StageIo::kMemory);
  EXPECT_THROW(key.Run(10), InputError);
  EXPECT_THROW(carve.Run(10), InputError);
  EXPECT_THROW(track.Run(10), InputError);

  int fitted_ok = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const int frame = 10 + int(i);
    SCOPED_TRACE("frame " + std::to_string(frame));
    const Frameset frameset = key.ReadFrameset(frame);
    const keying::KeyedFrameset keyed = key.Key(frameset);
    const SilhouetteSet silhouettes = key.Silhouettes(keyed);
    ASSERT_EQ(silhouettes.masks.size(), session->rig().cameras.size());
    for (std::size_t c = 0; c < silhouettes.masks.size(); ++c) {
      const std::string& name = session->rig().cameras[c].name;
      ASSERT_TRUE(silhouettes.unknown[c].empty()) << name << ": " << silhouettes.unknown[c];
      const cv::Mat written = cv::imread(layout.SilhouettePath(name, frame), cv::IMREAD_GRAYSCALE);
      ASSERT_EQ(written.size(), silhouettes.masks[c].size()) << name;
      EXPECT_EQ(cv::countNonZero(written != silhouettes.masks[c]), 0) << name;
      EXPECT_GT(cv::countNonZero(written), 100) << name;  // someone is in view
      EXPECT_EQ(keyed.result.cameras[c].record.flags, key_files->result().report.cameras[c].frames[i].flags) << name;
    }

    const OccupancyGrid truth = LoadOccupancy(layout.TruthOccupancyPath(frame));
    const FrameCarveRecord hull = carve.Carve(silhouettes, &truth);
    const OccupancyGrid written = LoadOccupancy(layout.Hulls().Occupancy(frame));
    EXPECT_EQ(hull.result.occupancy.occupied, written.occupied);
    EXPECT_GT(hull.result.occupied_voxels, 1000);
    ASSERT_TRUE(hull.truth.has_value());
    EXPECT_EQ(hull.truth->missed, carve_files->result().records[i].truth->missed);
    EXPECT_EQ(hull.truth->phantom, carve_files->result().records[i].truth->phantom);

    HullSurfaceFrame surface;
    surface.frame = frame;
    surface.points = hull.result.surface.points;
    surface.normals = hull.result.surface.normals;
    const HullSurfaceFrame read_back = track.ReadHull(frame);
    EXPECT_EQ(surface.points, read_back.points);
    EXPECT_EQ(surface.normals, read_back.normals);

    const TrackedFrame pose = track.Track(surface);
    const TrackedFrame& expected = tracked.frames[i];
    EXPECT_EQ(pose.fit.status, expected.fit.status);
    EXPECT_EQ(pose.fit.pose.root_position, expected.fit.pose.root_position);
    ASSERT_EQ(pose.fit.pose.angles.size(), expected.fit.pose.angles.size());
    for (std::size_t j = 0; j < pose.fit.pose.angles.size(); ++j)
      EXPECT_EQ(pose.fit.pose.angles[j], expected.fit.pose.angles[j]) << "joint " << j;
    fitted_ok += pose.fit.status == FitStatus::kOk;
  }
  EXPECT_GE(fitted_ok, 2);  // the chain does real work: the fits are good, not merely equal
}

}  // namespace
}  // namespace hullcap
