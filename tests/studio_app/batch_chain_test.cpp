// `hullcap batch --stages key,carve,track` chains the stages frame by frame in memory: it must leave
// the files `hullcap key`, `carve` and `track` leave one after another (a truncated frame image
// flagged, not fatal), its frame records must be the ones the separate commands accept as valid, and
// a batch killed half-way and run again must end with the files of an uninterrupted one.
#include "command_run.h"
#include "folder_contents.h"

#include "tests/distributed/process_helpers.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using testing::CommandRun;
using testing::Hullcap;
using testing::Differences;
using testing::FolderContents;
using testing::Slurp;

// Fields that differ between two runs of the same inputs: wall-clock times, and the fingerprints
// (they hash the input files' modification times, which each run sets anew).
bool IsRunSpecific(const std::string& key) { return testing::IsTimingField(key) || key == "fingerprint"; }

FolderContents Tree(const fs::path& dir) { return testing::ReadFolderContents(dir, IsRunSpecific); }

std::size_t FileCount(const fs::path& dir) {
  std::size_t n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

// A copy that keeps modification times (the frame records hold the inputs' times).
void CopyTree(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(from))
    if (e.is_regular_file()) fs::last_write_time(to / fs::relative(e.path(), from), e.last_write_time());
}

// A small studio made once: an 8-camera 320x240 ring, the performer's template from a 3-frame scan,
// and a 6-frame performance in which one camera's image of frame 2 is cut short.
class BatchChain : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    if (!root_.empty()) fs::remove_all(root_);
  }
  static bool MakeStudio() {
    if (!root_.empty()) return ok_;
    root_ = fs::temp_directory_path() / ("hullcap_batch_chain_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string r = root_.string();
    ok_ = Hullcap("rig ring --out " + r + "/rig.json --width 320 --height 240 --per-ring 4").code == 0 &&
          Hullcap("simulate --rig " + r + "/rig.json --out " + r + "/scan --motion scan --frames 3").code == 0 &&
          Hullcap("simulate --rig " + r + "/rig.json --out " + r + "/perf --motion gestures --frames 6").code == 0 &&
          Hullcap("key " + r + "/scan --quiet").code == 0 && Hullcap("carve " + r + "/scan").code == 0 &&
          Hullcap("scan " + r + "/scan").code == 0;
    if (!ok_) return false;
    template_ = r + "/scan/template/template.json";
    // One camera's image of frame 2 cut to half its bytes: that silhouette is flagged, the rest go on.
    const fs::path frames = root_ / "perf" / "frames";
    fs::path victim;
    for (const auto& cam : fs::directory_iterator(frames))
      if (cam.is_directory() && (victim.empty() || cam.path() < victim)) victim = cam.path();
    for (const auto& f : fs::directory_iterator(victim))
      if (f.path().filename().string().rfind("000002.", 0) == 0) fs::resize_file(f.path(), fs::file_size(f.path()) / 2);
    return ok_;
  }

  static fs::path root_;
  static std::string template_;
  static bool ok_;
};
fs::path BatchChain::root_;
std::string BatchChain::template_;
bool BatchChain::ok_ = false;

TEST_F(BatchChain, ChainedBatchWritesWhatTheSeparateCommandsWrite) {
  ASSERT_TRUE(MakeStudio()) << "the small studio could not be made";
  const fs::path separate = root_ / "separate", chained = root_ / "chained";
  CopyTree(root_ / "perf", separate);
  CopyTree(root_ / "perf", chained);
  const std::string s = separate.string(), c = chained.string();
  ASSERT_EQ(Hullcap("key " + s + " --quiet").code, 0);
  ASSERT_EQ(Hullcap("carve " + s).code, 0);
  ASSERT_EQ(Hullcap("track " + s + " --template " + template_ + " --quiet").code, 0);
  const CommandRun batch = Hullcap("batch " + c + " --stages key,carve,track --template " + template_ + " --progress 0");
  ASSERT_EQ(batch.code, 0) << batch.output;
  EXPECT_NE(batch.output.find("key, carve, track chained"), std::string::npos) << batch.output;
  // The truncated image: flagged by the keyer and the carver, in both runs.
  EXPECT_NE(batch.output.find("key: 6 frames, 6 computed, 0 valid from an earlier run, 1 flagged"), std::string::npos)
      << batch.output;
  EXPECT_NE(batch.output.find("carve: 6 frames, 6 computed, 0 valid from an earlier run, 1 flagged"), std::string::npos)
      << batch.output;
  const auto expected = Tree(separate);
  ASSERT_GT(expected.size(), 100u);
  for (const std::string& d : Differences(expected, Tree(chained))) ADD_FAILURE() << "chained batch: " << d;

  // The separate commands take the chained batch's frames as done: its records name the inputs they name.
  for (const std::string& cmd : {"key " + c + " --quiet", "carve " + c, "track " + c + " --template " + template_ + " --quiet"}) {
    const CommandRun again = Hullcap(cmd);
    EXPECT_EQ(again.code, 0) << cmd << ": " << again.output;
    EXPECT_NE(again.output.find("6 frames, 0 computed, 6 valid from an earlier run"), std::string::npos)
        << cmd << " after the chained batch: " << again.output;
  }
  // And the batch takes the separate commands' frames as done.
  const CommandRun reused = Hullcap("batch " + s + " --stages key,carve,track --template " + template_ + " --progress 0");
  EXPECT_EQ(reused.code, 0) << reused.output;
  EXPECT_NE(reused.output.find("track: 6 frames, 0 computed, 6 valid from an earlier run"), std::string::npos)
      << reused.output;
  for (const std::string& d : Differences(expected, Tree(separate))) ADD_FAILURE() << "batch over finished frames: " << d;
}

TEST_F(BatchChain, ABatchKilledHalfWayEndsAsAnUninterruptedOne) {
  ASSERT_TRUE(MakeStudio()) << "the small studio could not be made";
  const fs::path whole = root_ / "whole", work = root_ / "work";
  CopyTree(root_ / "perf", whole);
  const std::string args = " --stages key,carve,track --template " + template_ + " --progress 0";
  ASSERT_EQ(Hullcap("batch " + whole.string() + args).code, 0);
  const auto expected = Tree(whole);
  // Killed once the given number of pose files exists (frames part-way through the chain), then the
  // same command again.
  int resumed = 0;
  for (std::size_t poses : {std::size_t(1), std::size_t(3)}) {
    CopyTree(root_ / "perf", work);
    const std::string log = (root_ / "killed.log").string();
    const pid_t pid = distributed::testing::Spawn(
        {HULLCAP_EXE, "batch", work.string(), "--stages", "key,carve,track", "--template", template_, "--progress", "0"},
        log);
    ASSERT_GT(pid, 0);
    while (FileCount(work / "tracking") < poses && ::waitpid(pid, nullptr, WNOHANG) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ::kill(-pid, SIGKILL);
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    const CommandRun again = Hullcap("batch " + work.string() + args);
    ASSERT_EQ(again.code, 0) << again.output;
    resumed += again.output.find("track: 6 frames, 6 computed") == std::string::npos;
    for (const std::string& d : Differences(expected, Tree(work)))
      ADD_FAILURE() << "killed at " << poses << " pose files, run again: " << d;
  }
  // At least one kill left finished frames that the second run skipped.
  EXPECT_GE(resumed, 1);
}

}  // namespace
}  // namespace hullcap
