// The live pipeline (live/live_pipeline.h) against the same stages run one frame after another:
// the same poses, whole framesets dropped at the entrance when the source is faster, and its options.
#include "live/live_pipeline.h"

#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "common/input_error.h"
#include "icp/track_stage.h"
#include "session/session.h"
#include "tests/live/live_take.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

namespace hullcap::live {
namespace {
namespace fs = std::filesystem;

struct Stages {
  std::shared_ptr<const keying::KeyStage> key;
  std::shared_ptr<const CarveStage> carve;
  std::shared_ptr<const TrackStage> track;
};

class LivePipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("hullcap_live_pipeline_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    take_ = new testing::LiveTake(testing::MakeLiveTake(*dir_));
    auto session = std::make_shared<const Session>(Session::Open(take_->session_dir));
    SessionCarveOptions co;
    co.carve.voxel_size = 0.01;
    co.carve.mesh = false;  // as `hullcap live` carves: the tracker takes the surface
    co.write_ply = false;
    stages_ = new Stages{
        std::make_shared<const keying::KeyStage>(session, keying::KeySessionOptions{}, nullptr, nullptr, StageIo::kMemory),
        std::make_shared<const CarveStage>(session, co, StageIo::kMemory),
        std::make_shared<const TrackStage>(session, take_->template_path, TrackOptions{}, StageIo::kMemory)};
    framesets_ = new std::vector<Frameset>;
    for (int i = 0; i < take_->frame_count; ++i)
      framesets_->push_back(stages_->key->ReadFrameset(take_->first_frame + i));
  }
  static void TearDownTestSuite() {
    if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(*dir_);
    delete framesets_;
    delete stages_;
    delete take_;
    delete dir_;
  }

  // The offline chain on one frameset: key, silhouettes, carve, track (from `start` when given).
  static TrackedFrame Offline(const Frameset& fs, const BodyPose* start) {
    const FrameCarveRecord hull = stages_->carve->Carve(stages_->key->Silhouettes(stages_->key->Key(fs)));
    HullSurfaceFrame s;
    s.frame = fs.frame;
    s.points = hull.result.surface.points;
    s.normals = hull.result.surface.normals;
    return stages_->track->Track(s, start);
  }

  static void ExpectSamePose(const TrackedFrame& got, const TrackedFrame& want) {
    EXPECT_EQ(got.frame, want.frame);
    EXPECT_EQ(got.fit.status, want.fit.status);
    EXPECT_EQ(got.fit.pose.root_position, want.fit.pose.root_position);
    ASSERT_EQ(got.fit.pose.angles.size(), want.fit.pose.angles.size());
    for (std::size_t j = 0; j < got.fit.pose.angles.size(); ++j)
      EXPECT_EQ(got.fit.pose.angles[j], want.fit.pose.angles[j]) << "joint " << j;
  }

  // Pushes framesets back to back into an entrance of 2 and checks the counts and poses.
  static void DropAndCheck(const std::vector<TrackedFrame>& offline, int max_in_flight);

  static fs::path* dir_;
  static testing::LiveTake* take_;
  static Stages* stages_;
  static std::vector<Frameset>* framesets_;
};
fs::path* LivePipelineTest::dir_ = nullptr;
testing::LiveTake* LivePipelineTest::take_ = nullptr;
Stages* LivePipelineTest::stages_ = nullptr;
std::vector<Frameset>* LivePipelineTest::framesets_ = nullptr;

// Every frame through the pipeline (waiting at the entrance, none dropped), the take looped twice so
// that the start from the previous pose crosses the loop: the poses are exactly those of the stages
// run one frame after another with the same starts (each stage is deterministic; threads only overlap
// frames).
TEST_F(LivePipelineTest, PosesEqualTheOfflineStages) {
  const int n = 2 * int(framesets_->size());
  std::vector<TrackedFrame> offline;
  const BodyPose* start = nullptr;
  for (int k = 0; k < n; ++k) {
    offline.push_back(Offline((*framesets_)[std::size_t(k) % framesets_->size()], start));
    start = offline.back().fit.status == FitStatus::kOk ? &offline.back().fit.pose : nullptr;
  }

  LiveOptions o;
  o.when_full = WhenFull::kWait;
  std::vector<LiveFrame> got;
  LivePipeline pipeline(stages_->key, stages_->carve, stages_->track, o, [&](const LiveFrame& f) { got.push_back(f); });
  for (int k = 0; k < n; ++k) EXPECT_TRUE(pipeline.Push((*framesets_)[std::size_t(k) % framesets_->size()]));
  const LiveResult r = pipeline.Finish();

  EXPECT_EQ(r.frames_in, n);
  EXPECT_EQ(r.frames_processed, n);
  EXPECT_EQ(r.frames_dropped, 0);
  ASSERT_EQ(int(got.size()), n);
  int ok = 0;
  for (int k = 0; k < n; ++k) {
    SCOPED_TRACE("push " + std::to_string(k));
    EXPECT_EQ(got[std::size_t(k)].sequence, k);
    ExpectSamePose(got[std::size_t(k)].pose, offline[std::size_t(k)]);
    EXPECT_EQ(got[std::size_t(k)].flagged, offline[std::size_t(k)].fit.status != FitStatus::kOk);
    EXPECT_GT(got[std::size_t(k)].hull.result.occupied_voxels, 1000);
    EXPECT_EQ(got[std::size_t(k)].silhouettes.masks.size(), 8u);
    ok += offline[std::size_t(k)].fit.status == FitStatus::kOk;
  }
  EXPECT_GE(ok, n - 2);  // real fits, not merely equal ones
  EXPECT_EQ(r.frames_flagged, n - ok);
  EXPECT_EQ(r.cameras, 8);
  EXPECT_EQ(r.width, 320);
  EXPECT_EQ(r.height, 240);
  EXPECT_EQ(r.voxel_size, 0.01);
  EXPECT_EQ(r.latency_ms.count, n);
  EXPECT_EQ(r.key_ms.count, n);
  EXPECT_LE(r.latency_ms.p50, r.latency_ms.p95);
  EXPECT_LE(r.latency_ms.p95, r.latency_ms.max);
}

// A source much faster than the pipeline (framesets pushed back to back into an entrance of 2):
// whole framesets are dropped and counted, every frameset is either processed or dropped, and the
// frames that are processed have the poses the stages give them (each from the template alone, so
// the drops cannot change them). Both bounds drop: the frames in flight (default) and, with that
// bound lifted, the entrance queue itself.
TEST_F(LivePipelineTest, AFastSourceDropsWholeFramesetsAtTheEntrance) {
  std::vector<TrackedFrame> offline;
  for (const Frameset& fs : *framesets_) offline.push_back(Offline(fs, nullptr));
  for (const int max_in_flight : {LiveOptions{}.max_in_flight, 64}) {
    SCOPED_TRACE("max_in_flight " + std::to_string(max_in_flight));
    DropAndCheck(offline, max_in_flight);
  }
}

void LivePipelineTest::DropAndCheck(const std::vector<TrackedFrame>& offline, int max_in_flight) {
  LiveOptions o;
  o.input_capacity = 2;
  o.max_in_flight = max_in_flight;
  o.when_full = WhenFull::kDrop;
  o.from_previous = false;
  std::vector<LiveFrame> got;
  LivePipeline pipeline(stages_->key, stages_->carve, stages_->track, o, [&](const LiveFrame& f) { got.push_back(f); });
  const int n = 40;
  int refused = 0;
  int built = 0;
  for (int k = 0; k < n; ++k) {
    // Half of them built on demand, as the cameras' conversion is: a dropped frameset is never built.
    const Frameset& fs = (*framesets_)[std::size_t(k) % framesets_->size()];
    refused += k % 2 ? !pipeline.Push([&] { ++built; return fs; }) : !pipeline.Push(fs);
  }
  const LiveResult r = pipeline.Finish();

  EXPECT_EQ(r.frames_in, n);
  EXPECT_GT(r.frames_dropped, 0);
  EXPECT_EQ(r.frames_dropped, refused);
  EXPECT_EQ(r.frames_in, r.frames_processed + r.frames_dropped);
  ASSERT_EQ(int(got.size()), r.frames_processed);
  EXPECT_GE(r.frames_processed, 1);
  long long last = -1;
  for (const LiveFrame& f : got) {
    SCOPED_TRACE("push " + std::to_string(f.sequence));
    EXPECT_GT(f.sequence, last);  // in order, each once
    last = f.sequence;
    const std::size_t i = std::size_t(f.sequence) % framesets_->size();
    EXPECT_EQ(f.frame, (*framesets_)[i].frame);
    ExpectSamePose(f.pose, offline[i]);
  }
  EXPECT_EQ(got.front().sequence, 0);  // the first frameset finds the entrance empty
  int processed_built = 0;
  for (const LiveFrame& f : got) processed_built += f.sequence % 2;
  EXPECT_EQ(built, processed_built);
}

// A callback that throws does not stop the frames; Finish() reports it.
TEST_F(LivePipelineTest, ACallbackErrorIsReportedByFinish) {
  LiveOptions o;
  o.when_full = WhenFull::kWait;
  int calls = 0;
  LivePipeline pipeline(stages_->key, stages_->carve, stages_->track, o, [&](const LiveFrame&) {
    ++calls;
    throw std::runtime_error("the viewer is gone");
  });
  pipeline.Push((*framesets_)[0]);
  pipeline.Push((*framesets_)[1]);
  try {
    pipeline.Finish();
    ADD_FAILURE() << "Finish() did not report the callback's error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the viewer is gone"), std::string::npos) << e.what();
  }
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(pipeline.Snapshot().frames_processed, 2);
  EXPECT_THROW(pipeline.Push((*framesets_)[0]), std::logic_error);
}

// A frameset of the wrong rig is a flagged frame, and the pipeline goes on.
TEST_F(LivePipelineTest, ABadFramesetIsFlaggedAndTheNextFits) {
  LiveOptions o;
  o.when_full = WhenFull::kWait;
  std::vector<LiveFrame> got;
  LivePipeline pipeline(stages_->key, stages_->carve, stages_->track, o, [&](const LiveFrame& f) { got.push_back(f); });
  Frameset bad = (*framesets_)[0];
  bad.cameras.pop_back();
  pipeline.Push(bad);
  pipeline.Push((*framesets_)[0]);
  const LiveResult r = pipeline.Finish();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(got[0].flagged);
  EXPECT_EQ(got[0].pose.fit.status, FitStatus::kFailed);
  EXPECT_NE(got[0].problem.find("keying failed"), std::string::npos) << got[0].problem;
  ExpectSamePose(got[1].pose, Offline((*framesets_)[0], nullptr));  // from the template again
  EXPECT_EQ(r.frames_flagged, 1 + (got[1].pose.fit.status != FitStatus::kOk));
}

TEST(LiveOptionsTest, CheckNamesTheField) {
  EXPECT_EQ(LiveOptions{}.Check(), "");
  LiveOptions o;
  o.input_capacity = 0;
  EXPECT_NE(o.Check().find("input_capacity"), std::string::npos) << o.Check();
  o = LiveOptions{};
  o.handoff_capacity = 0;
  EXPECT_NE(o.Check().find("handoff_capacity"), std::string::npos) << o.Check();
  o = LiveOptions{};
  o.input_capacity = 1000;
  EXPECT_NE(o.Check().find("input_capacity"), std::string::npos) << o.Check();
  o = LiveOptions{};
  o.max_in_flight = 0;
  EXPECT_NE(o.Check().find("max_in_flight"), std::string::npos) << o.Check();
  o = LiveOptions{};
  o.when_full = WhenFull(7);
  EXPECT_NE(o.Check().find("when_full"), std::string::npos) << o.Check();
}

TEST(LiveOptionsTest, ThePipelineRefusesBadOptionsAndMissingStages) {
  LiveOptions o;
  o.input_capacity = -1;
  try {
    LivePipeline p(nullptr, nullptr, nullptr, o);
    ADD_FAILURE() << "bad options were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("input_capacity"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LivePipeline(nullptr, nullptr, nullptr, LiveOptions{}), InputError);
}

TEST(LiveResultTest, PercentilesAreNearestRank) {
  std::vector<double> ms;
  for (int i = 100; i >= 1; --i) ms.push_back(i);
  const MsFigures f = Summarise(ms);
  EXPECT_EQ(f.count, 100);
  EXPECT_DOUBLE_EQ(f.mean, 50.5);
  EXPECT_EQ(f.p50, 50);
  EXPECT_EQ(f.p95, 95);
  EXPECT_EQ(f.max, 100);
  EXPECT_EQ(Summarise({}).count, 0);
  EXPECT_EQ(Summarise({7}).p95, 7);
}

}  // namespace
}  // namespace hullcap::live
