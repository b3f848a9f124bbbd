// The frame runner in one process: resume semantics, flagged and failed frames, pooled sessions.
// (distributed_mpi_test.cpp runs the same under mpirun.)
#include "studio_app/distributed/frame_runner.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/fingerprint.h"
#include "studio_app/distributed/frame_ledger.h"
#include "tests/distributed/probe_task.h"
#include "tests/distributed/test_dirs.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

namespace hullcap::distributed {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

class FrameRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::ProbeSessionOptions so;
    so.frames = 12;
    so.first_frame = 5;
    testing::WriteProbeSession(dir.path(), so);
    session = std::make_shared<const Session>(Session::Open(dir.path()));
    options.mpi = MpiMode::kOff;
    options.progress_seconds = 0;
  }
  RunSummary Run(const testing::ProbeOptions& po = {}) {
    return RunFrames(testing::MakeProbeTask(session, po), SessionFrames(), options);
  }
  std::vector<int> SessionFrames() const {
    std::vector<int> f;
    for (int i = session->first_frame(); i < session->end_frame(); ++i) f.push_back(i);
    return f;
  }
  std::string Out(const std::string& rel) const { return dir / ("probe/" + rel); }
  std::vector<int> Computed(const RunSummary& s) const {
    std::vector<int> frames;
    for (const FrameRecord& r : s.tasks.at(0).records)
      if (r.computed) frames.push_back(r.frame);
    return frames;
  }

  ScratchDir dir{"runner"};
  std::shared_ptr<const Session> session;
  RunOptions options;
};

TEST_F(FrameRunnerTest, ComputesEveryFrameInOrderWithTheStagesResult) {
  const RunSummary s = Run();
  ASSERT_EQ(s.tasks.size(), 1u);
  const TaskSummary& t = s.tasks[0];
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(t.computed, 12);
  EXPECT_EQ(t.reused, 0);
  ASSERT_EQ(t.records.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    const FrameRecord& r = t.records[i];
    EXPECT_EQ(r.frame, 5 + i);
    EXPECT_EQ(r.status, FrameStatus::kOk);
    // The record is the stage's own result: compare with the computation done directly.
    const auto j = nlohmann::json::parse(r.record_json);
    EXPECT_EQ(j.at("checksum"), HexDigest(testing::ProbeChecksum(*session, r.frame, 4, nullptr)));
    EXPECT_TRUE(fs::exists(LedgerPath(dir / "probe/frame_records", r.frame)));
  }
  const auto summary = nlohmann::json::parse(testing::Slurp(Out("probe.json")));
  ASSERT_EQ(summary.at("frames").size(), 12u);
  EXPECT_EQ(summary.at("frames")[3].at("frame"), 8);
  EXPECT_EQ(s.rank_stats.at(0).frames_computed, 12);
}

TEST_F(FrameRunnerTest, ARerunComputesOnlyMissingOrInvalidFrames) {
  Run();
  const auto reference = testing::Snapshot(dir / "probe");
  RunSummary s = Run();
  EXPECT_EQ(s.tasks[0].computed, 0);
  EXPECT_EQ(s.tasks[0].reused, 12);
  EXPECT_EQ(testing::Snapshot(dir / "probe"), reference);  // the merged summary is rebuilt byte for byte

  fs::remove(Out("000007.bin"));                                    // output lost
  std::string bytes = testing::Slurp(Out("000009.bin"));
  bytes[10] ^= 1;
  WriteFileAtomically(Out("000009.bin"), bytes);                     // output damaged, same size
  WriteFileAtomically(LedgerPath(Out("frame_records"), 11), "{\"format\":");  // record cut short
  s = Run();
  EXPECT_EQ(Computed(s), (std::vector<int>{7, 9, 11}));
  EXPECT_EQ(testing::Snapshot(dir / "probe"), reference);

  // An input frame rewritten with other pixels: that frame only.
  cv::Mat img = session->ReadFrame(1, 14);
  img.at<cv::Vec3b>(0, 0)[0] ^= 0xFF;
  {
    ScratchDir scratch("runner_rewrite");
    SessionWriter w(scratch / "s", session->info(), session->rig());
    w.WriteFrame(1, 14, img);
    fs::rename(scratch / "s/frames/cam01/000014.png", session->FramePath(1, 14));
  }
  s = Run();
  EXPECT_EQ(Computed(s), (std::vector<int>{14}));
  EXPECT_NE(testing::Slurp(Out("000014.bin")), reference.at("000014.bin"));

  // Other options: every frame.
  testing::ProbeOptions po;
  po.work_rounds = 5;
  s = Run(po);
  EXPECT_EQ(s.tasks[0].computed, 12);
}

TEST_F(FrameRunnerTest, FlaggedFramesAreDoneAndFailedFramesAreRetried) {
  testing::ProbeOptions po;
  po.flag_frames = {6};
  po.fail_frames = {8, 10};
  RunSummary s = Run(po);
  const TaskSummary& t = s.tasks[0];
  EXPECT_FALSE(s.complete());
  EXPECT_EQ(t.computed, 10);
  EXPECT_EQ(t.flagged, 1);
  EXPECT_EQ(t.failed, 2);
  ASSERT_EQ(t.problems.size(), 2u);
  EXPECT_NE(t.problems[0].find("probe frame 8 failed"), std::string::npos) << t.problems[0];
  EXPECT_EQ(t.records[1].status, FrameStatus::kFlagged);
  EXPECT_NE(t.records[1].message.find("frame 6"), std::string::npos);
  EXPECT_EQ(t.records[3].status, FrameStatus::kFailed);
  EXPECT_FALSE(fs::exists(LedgerPath(Out("frame_records"), 8)));
  EXPECT_TRUE(fs::exists(Out("probe.json")));  // the summary names the failed frames

  po.fail_frames.clear();
  s = Run(po);
  EXPECT_EQ(Computed(s), (std::vector<int>{8, 10}));
  EXPECT_EQ(s.tasks[0].flagged, 1);  // frame 6 stays flagged, from the earlier run
  EXPECT_TRUE(s.complete());
  options.recompute_flagged = true;
  s = Run(po);
  EXPECT_EQ(Computed(s), (std::vector<int>{6}));
}

TEST_F(FrameRunnerTest, PooledSessionsGiveEachSessionItsOwnResult) {
  ScratchDir other("runner_other");
  testing::ProbeSessionOptions so;
  so.frames = 5;
  so.cameras = 2;
  testing::WriteProbeSession(other.path(), so);
  auto second = std::make_shared<const Session>(Session::Open(other.path()));
  std::vector<int> second_frames{0, 1, 2, 3, 4};
  RunFrames(testing::MakeProbeTask(second, {}), second_frames, options);
  Run();
  const auto ref_a = testing::Snapshot(dir / "probe"), ref_b = testing::Snapshot(other / "probe");
  fs::remove_all(dir / "probe");
  fs::remove_all(other / "probe");
  const RunSummary s = RunFrameTasks(
      {{testing::MakeProbeTask(session, {}), SessionFrames()}, {testing::MakeProbeTask(second, {}), second_frames}},
      options);
  ASSERT_EQ(s.tasks.size(), 2u);
  EXPECT_EQ(s.tasks[0].computed, 12);
  EXPECT_EQ(s.tasks[1].computed, 5);
  EXPECT_EQ(testing::Snapshot(dir / "probe"), ref_a);
  EXPECT_EQ(testing::Snapshot(other / "probe"), ref_b);
}

// The pid of a process that has ended (a child, reaped).
std::string EndedPid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return std::to_string(pid);
}

TEST_F(FrameRunnerTest, LeftoverTemporariesAreSweptAfterACompleteRun) {
  const std::string dead = EndedPid();
  fs::create_directories(Out("frame_records"));
  WriteFileAtomically(Out("000005.bin.tmp-" + dead), std::string("half"));
  WriteFileAtomically(Out("frame_records/000005.json.tmp-" + dead), std::string("half"));
  WriteFileAtomically(Out("notes.tmp-x"), std::string("not ours"));
  WriteFileAtomically(Out(".000005.tmp-" + dead + ".ply"), std::string("half"));  // the mesh writer's form
  WriteFileAtomically(Out("notes.tmp-12.ply~"), std::string("not ours"));
  WriteFileAtomically(Out("000006.bin.tmp-1"), std::string("being written"));  // a running process' (init)
  Run();
  EXPECT_FALSE(fs::exists(Out("000005.bin.tmp-" + dead)));
  EXPECT_FALSE(fs::exists(Out("frame_records/000005.json.tmp-" + dead)));
  EXPECT_TRUE(fs::exists(Out("notes.tmp-x")));
  EXPECT_FALSE(fs::exists(Out(".000005.tmp-" + dead + ".ply")));
  EXPECT_TRUE(fs::exists(Out("notes.tmp-12.ply~")));
  EXPECT_TRUE(fs::exists(Out("000006.bin.tmp-1")));
}

TEST_F(FrameRunnerTest, BadOptionsAndTasksAreRejected) {
  options.chunk_frames = -1;
  EXPECT_THROW(Run(), InputError);
  options.chunk_frames = 0;
  options.threads_per_rank = -2;
  EXPECT_THROW(Run(), InputError);
  options.threads_per_rank = 1;  // a valid limit
  EXPECT_EQ(Run().tasks[0].computed, 12);
  FrameTask no_run;
  no_run.stage = "empty";
  EXPECT_THROW(RunFrames(no_run, {1}, options), InputError);
  EXPECT_THROW(ParseMpiMode("sometimes"), InputError);
}

}  // namespace
}  // namespace hullcap::distributed

namespace hullcap::distributed {
namespace {

// A stage that allows concurrent frames is computed over the process' threads; the records and the
// summary are those of the frame-by-frame run.
TEST_F(FrameRunnerTest, ConcurrentFramesRunInParallelWithTheSameRecords) {
  if (std::thread::hardware_concurrency() < 2) GTEST_SKIP() << "needs two cores";
  const RunSummary one_by_one = Run();
  const std::string summary = testing::Slurp(Out("probe.json"));
  fs::remove_all(dir / "probe");
  FrameTask task = testing::MakeProbeTask(session, {});
  task.concurrent_frames = true;
  std::atomic<int> running{0}, most{0};
  const auto run = task.run;
  task.run = [&](int frame) {
    const int now = ++running;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(30));  // long enough for the frames to overlap
    FrameOutcome out = run(frame);
    --running;
    return out;
  };
  options.threads_per_rank = 2;
  const RunSummary parallel = RunFrames(task, SessionFrames(), options);
  EXPECT_GE(most.load(), 2);
  ASSERT_EQ(parallel.tasks.at(0).records.size(), one_by_one.tasks.at(0).records.size());
  for (std::size_t i = 0; i < parallel.tasks[0].records.size(); ++i) {
    EXPECT_EQ(parallel.tasks[0].records[i].frame, one_by_one.tasks[0].records[i].frame);
    EXPECT_EQ(parallel.tasks[0].records[i].record_json, one_by_one.tasks[0].records[i].record_json);
  }
  EXPECT_EQ(testing::Slurp(Out("probe.json")), summary);
  EXPECT_EQ(parallel.rank_stats.at(0).frames_computed, 12);
}

}  // namespace
}  // namespace hullcap::distributed
