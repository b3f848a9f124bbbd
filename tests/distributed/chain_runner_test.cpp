// Stages chained frame by frame in one process (chain_runner.h): a stage reads what the one before
// wrote of the same frame, a frame whose first stage fails is not computed in the later ones (and
// is retried by the next run), and the next run skips what is done.
#include "studio_app/distributed/chain_runner.h"

#include "common/atomic_file.h"
#include "common/fingerprint.h"
#include "common/input_error.h"
#include "tests/distributed/test_dirs.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <set>

namespace hullcap::distributed {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// Two stages over frames 0..7: "a" writes a/<frame>.txt, "b" reads it and writes b/<frame>.txt.
class ChainRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options.mpi = MpiMode::kOff;
    options.progress_seconds = 0;
  }
  std::string File(const std::string& stage, int frame) const { return dir / (stage + "/" + std::to_string(frame) + ".txt"); }

  ChainedTasks Chain() {
    std::vector<int> frames;
    for (int f = 0; f < 8; ++f) frames.push_back(f);
    FrameTask a;
    a.stage = "a";
    a.base_dir = dir.path();
    a.ledger_dir = dir / "a/records";
    a.fingerprint = [](int frame) { return "a" + std::to_string(frame); };
    a.run = [this](int frame) {
      if (fail_a.count(frame)) throw std::runtime_error("frame " + std::to_string(frame) + " cannot be read");
      ++a_runs;
      fs::create_directories(dir / "a");
      WriteFileAtomically(File("a", frame), "a of " + std::to_string(frame));
      FrameOutcome out;
      out.outputs = {"a/" + std::to_string(frame) + ".txt"};
      out.record_json = "{\"frame\":" + std::to_string(frame) + "}";
      return out;
    };
    FrameTask b;
    b.stage = "b";
    b.base_dir = dir.path();
    b.ledger_dir = dir / "b/records";
    b.fingerprint = [this](int frame) {
      Fingerprint fp(dir.path());
      fp.AddFile(File("a", frame));
      return fp.Digest();
    };
    b.run = [this](int frame) {
      ++b_runs;
      fs::create_directories(dir / "b");
      WriteFileAtomically(File("b", frame), ReadFile(File("a", frame)) + ", then b");
      FrameOutcome out;
      out.outputs = {"b/" + std::to_string(frame) + ".txt"};
      if (frame == 5) {
        out.status = FrameStatus::kFlagged;
        out.message = "b frame 5: odd";
      }
      return out;
    };
    b.finish = [this](const std::vector<FrameRecord>& records) { b_finished = int(records.size()); };
    ChainedTasks chain;
    chain.steps = {{TaskFrames{a, frames}}, {TaskFrames{b, frames}}};
    chain.after = [this](int step, int session, int frame, const FrameRecord& record) {
      std::lock_guard<std::mutex> lock(mu);
      EXPECT_EQ(session, 0);
      EXPECT_EQ(record.frame, frame);
      afters.insert({step, frame});
    };
    return chain;
  }

  ScratchDir dir{"chain_runner"};
  RunOptions options;
  std::set<int> fail_a;
  std::atomic<int> a_runs{0}, b_runs{0};
  int b_finished = 0;
  std::mutex mu;
  std::set<std::pair<int, int>> afters;
};

TEST_F(ChainRunnerTest, EachFrameGoesThroughTheStagesAndAFailedOneIsRetried) {
  fail_a = {2};
  std::vector<RunSummary> r = RunChainedTasks(Chain(), options);
  ASSERT_EQ(r.size(), 2u);
  const TaskSummary& a = r[0].tasks.at(0);
  const TaskSummary& b = r[1].tasks.at(0);
  EXPECT_EQ(a.computed, 7);
  EXPECT_EQ(a.failed, 1);
  EXPECT_EQ(b.computed, 7);
  EXPECT_EQ(b.flagged, 1);
  EXPECT_EQ(b.missing, 1);  // frame 2: its first stage failed, so it was not computed
  EXPECT_EQ(b.records.at(2).status, FrameStatus::kMissing);
  EXPECT_EQ(b_finished, 8);
  EXPECT_FALSE(r[1].complete());
  EXPECT_EQ(afters.size(), 16u);  // after every step of every frame, failed ones too
  EXPECT_FALSE(fs::exists(File("b", 2)));
  EXPECT_EQ(ReadFile(File("b", 7)), "a of 7, then b");

  // Again, the frame readable: only frame 2 is computed, in both stages.
  fail_a.clear();
  a_runs = b_runs = 0;
  r = RunChainedTasks(Chain(), options);
  EXPECT_EQ(a_runs, 1);
  EXPECT_EQ(b_runs, 1);
  EXPECT_EQ(r[0].tasks.at(0).reused, 7);
  EXPECT_EQ(r[1].tasks.at(0).reused, 7);
  EXPECT_TRUE(r[0].complete() && r[1].complete());
  EXPECT_EQ(ReadFile(File("b", 2)), "a of 2, then b");

  // A first stage computed again rewrites what the second read: the second follows.
  fs::remove(dir / "a/records/000004.json");
  a_runs = b_runs = 0;
  r = RunChainedTasks(Chain(), options);
  EXPECT_EQ(a_runs, 1);
  EXPECT_EQ(b_runs, 1);
}

TEST_F(ChainRunnerTest, StagesOverOtherFramesAreRefused) {
  ChainedTasks chain = Chain();
  chain.steps[1][0].frames.pop_back();
  EXPECT_THROW(RunChainedTasks(chain, options), InputError);
}

}  // namespace
}  // namespace hullcap::distributed
