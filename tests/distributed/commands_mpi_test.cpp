// `hullcap key` and `hullcap track` through the frame runner: one process writes what the library's
// KeySession / TrackSession write, `mpirun --oversubscribe -np 3` writes what one process writes (every
// file byte for byte, the frame records too; tracking.json up to its wall-clock field "seconds"), and
// a rank killed mid-run leaves valid frames that the rerun completes to the same files.
#include "capture/keying/key_session.h"
#include "carve/surface_cloud_io.h"
#include "icp/track_session.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "tests/support/synthetic_body.h"
#include "skeleton/template_io.h"
#include "tests/distributed/process_helpers.h"
#include "tests/distributed/test_dirs.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <dirent.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace hullcap::distributed {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::Snapshot;
using testing::Spawn;
using testing::Wait;
using Files = std::map<std::string, std::string>;

std::vector<std::string> Hullcap(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> a;
  if (ranks > 0) a = {HULLCAP_MPIEXEC, "--oversubscribe", "--allow-run-as-root", "-np", std::to_string(ranks)};
  a.push_back(HULLCAP_EXE);
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

Files Without(Files files, const std::string& prefix) {
  for (auto it = files.begin(); it != files.end();) it = it->first.rfind(prefix, 0) == 0 ? files.erase(it) : std::next(it);
  return files;
}

// tracking.json without its wall-clock time (which differs between any two runs).
std::string Untimed(const std::string& tracking_json) {
  nlohmann::json j = nlohmann::json::parse(tracking_json);
  EXPECT_TRUE(j.contains("seconds"));
  j.erase("seconds");
  return j.dump(1);
}

void ExpectSameFiles(Files a, Files b, const std::string& what) {
  ASSERT_TRUE(a.count("tracking.json") == b.count("tracking.json")) << what;
  if (a.count("tracking.json")) {
    EXPECT_EQ(Untimed(a.at("tracking.json")), Untimed(b.at("tracking.json"))) << what;
    a.erase("tracking.json");
    b.erase("tracking.json");
  }
  std::vector<std::string> names_a, names_b;
  for (const auto& [n, bytes] : a) names_a.push_back(n);
  for (const auto& [n, bytes] : b) names_b.push_back(n);
  ASSERT_EQ(names_a, names_b) << what;
  for (const auto& [name, bytes] : a) EXPECT_TRUE(b.at(name) == bytes) << what << ": " << name << " differs";
}

class CommandsMpiTest : public ::testing::Test {
 protected:
  int Run(int ranks, const std::vector<std::string>& args, int timeout_s = 60) {
    return Wait(Spawn(Hullcap(ranks, args), log), std::chrono::seconds(timeout_s));
  }
  std::string Log() const { return testing::Slurp(log); }

  // A small performance session from the simulator: 4 cameras of 320 x 240, a few frames.
  std::string SimulatedSession(int frames) {
    const std::string rig = tmp / "ring.json", s = tmp / "sim";
    EXPECT_EQ(Run(0, {"rig", "ring", "--out", rig, "--width", "320", "--height", "240", "--per-ring", "2"}), 0) << Log();
    EXPECT_EQ(Run(0, {"simulate", "--out", s, "--rig", rig, "--frames", std::to_string(frames), "--clean-plate", "6",
                      "--truth-voxel", "0", "--motion", "gestures"}),
              0)
        << Log();
    return s;
  }

  // A tracking session: the synthetic body's surface in random poses as each frame's hull (one frame
  // without a hull), and its template.
  std::string TrackingSession(int frames, std::string* template_path) {
    const std::string dir = tmp / "track";
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = frames;
    SessionWriter(dir, info, MakeRingRig(RingRigOptions{})).Finish();
    const SyntheticBody body = MakeSyntheticBody();
    *template_path = tmp / "template.json";
    SaveTemplate(MakeSyntheticTemplate(body), *template_path);
    std::mt19937 rng(5);
    fs::create_directories(dir + "/hulls");
    for (int f = 0; f < frames; ++f) {
      const BodyPose pose = RandomPose(body, RandomPoseOptions{}, rng);
      if (f == 2) continue;  // no hull: a failed (flagged) frame
      const TemplateSurface surface = SampleSyntheticSurface(body, pose, 0.015, 7 + f);
      SurfaceCloud cloud;
      cloud.points = surface.positions;
      cloud.normals = surface.normals;
      char name[32];
      std::snprintf(name, sizeof name, "/hulls/%06d_surface.ply", f);
      SaveSurfaceCloud(cloud, dir + name);
    }
    return dir;
  }

  ScratchDir tmp{"commands_mpi"};
  std::string log = tmp / "hullcap.log";
};

TEST_F(CommandsMpiTest, KeyAloneWritesWhatKeySessionWritesAndThreeRanksTheSame) {
  const std::string s = SimulatedSession(4);
  // The library in this process: the reference for the command's files.
  keying::KeySession(Session::Open(s), keying::KeySessionOptions{});
  const Files library = Snapshot(s + "/silhouettes");
  ASSERT_TRUE(library.count("keying.json"));
  fs::remove_all(s + "/silhouettes");

  ASSERT_EQ(Run(0, {"key", s, "--quiet"}), 0) << Log();
  const Files alone = Snapshot(s + "/silhouettes");
  ExpectSameFiles(Without(alone, "frame_records/"), library, "hullcap key vs KeySession");
  EXPECT_EQ(Without(alone, "frame_records/").size() + 4, alone.size()) << "one frame record per frame";
  fs::remove_all(s + "/silhouettes");

  // Three ranks, each with one thread (the models are auto-tuned in every rank).
  ASSERT_EQ(Run(3, {"key", s, "--quiet"}), 0) << Log();
  EXPECT_NE(Log().find("3 ranks (MPI)"), std::string::npos) << Log();
  ExpectSameFiles(Snapshot(s + "/silhouettes"), alone, "3 ranks vs one process");

  // A rerun (one process) finds every frame valid and writes the same summary.
  ASSERT_EQ(Run(0, {"key", s, "--quiet"}), 0) << Log();
  EXPECT_NE(Log().find("4 valid from an earlier run"), std::string::npos) << Log();
  ExpectSameFiles(Snapshot(s + "/silhouettes"), alone, "rerun");
}

// Down the pipeline: a rerun of key (here the batch's key stage, which is the command's) rewrites
// keying.json but changes no frame's keying, so carve reuses every frame; keying one frame again (its mask was deleted) recomputes that frame's hull only.
TEST_F(CommandsMpiTest, KeyAgainRecarvesOnlyTheFramesWhoseSilhouettesChanged) {
  const std::string s = SimulatedSession(4);
  ASSERT_EQ(Run(0, {"key", s, "--quiet"}), 0) << Log();
  const Files alone = Snapshot(s + "/silhouettes");
  ASSERT_EQ(Run(0, {"carve", s, "--voxel", "0.05"}), 0) << Log();
  // The batch's key stage is the command's: it finds the command's frames valid.
  std::string before = Log();
  ASSERT_EQ(Run(0, {"batch", s, "--stages", "key", "--quiet"}), 0) << Log();
  EXPECT_NE(Log().find("key: 4 frames, 0 computed, 4 valid from an earlier run", before.size()), std::string::npos) << Log();
  EXPECT_EQ(Snapshot(s + "/silhouettes"), alone) << "keying.json rewritten with the same bytes";
  before = Log();
  ASSERT_EQ(Run(0, {"carve", s, "--voxel", "0.05"}), 0) << Log();
  EXPECT_NE(Log().find("carve: 4 frames, 0 computed, 4 valid from an earlier run", before.size()), std::string::npos) << Log();
  fs::remove(s + "/silhouettes/cam01/000002.png");
  ASSERT_EQ(Run(0, {"key", s, "--quiet"}), 0) << Log();
  EXPECT_EQ(Snapshot(s + "/silhouettes"), alone) << "frame 2 keyed again, the same bytes";
  before = Log();
  ASSERT_EQ(Run(0, {"carve", s, "--voxel", "0.05"}), 0) << Log();
  EXPECT_NE(Log().find("carve: 4 frames, 1 computed, 3 valid from an earlier run", before.size()), std::string::npos) << Log();
}

TEST_F(CommandsMpiTest, TrackAloneWritesWhatTrackSessionWritesAndThreeRanksTheSame) {
  std::string tmpl;
  const std::string s = TrackingSession(6, &tmpl);
  TrackSession(s, tmpl, TrackOptions{});
  const Files library = Snapshot(s + "/tracking");
  ASSERT_TRUE(library.count("joints.csv"));
  fs::remove_all(s + "/tracking");

  ASSERT_EQ(Run(0, {"track", s, "--template", tmpl, "--quiet"}), 0) << Log();
  const Files alone = Snapshot(s + "/tracking");
  ExpectSameFiles(Without(alone, "frame_records/"), library, "hullcap track vs TrackSession");
  const nlohmann::json summary = nlohmann::json::parse(alone.at("tracking.json"));
  EXPECT_EQ(summary.at("frames_failed"), 1);  // the frame without a hull
  EXPECT_GE(summary.at("frames_ok").get<int>(), 4);
  fs::remove_all(s + "/tracking");

  ASSERT_EQ(Run(3, {"track", s, "--template", tmpl, "--quiet"}), 0) << Log();
  EXPECT_NE(Log().find("3 ranks (MPI)"), std::string::npos) << Log();
  ExpectSameFiles(Snapshot(s + "/tracking"), alone, "3 ranks vs one process");

  // Frames that depend on each other are refused over several ranks, with a sentence.
  const std::string before = Log();
  EXPECT_NE(Run(3, {"track", s, "--template", tmpl, "--from-previous", "--quiet"}), 0);
  EXPECT_NE(Log().find("--from-previous", before.size()), std::string::npos) << Log();
  EXPECT_NE(Log().find("cannot be spread over 3 ranks", before.size()), std::string::npos) << Log();
}

// The pid of rank `rank` of a job whose ranks carry HULLCAP_TEST_TAG=tag in their environment, or -1.
pid_t FindRank(const std::string& tag, int rank) {
  const std::string want_tag = "HULLCAP_TEST_TAG=" + tag, want_rank = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string env = testing::Slurp(e.path().string() + "/environ");
    bool tag_ok = false, rank_ok = false;
    for (std::size_t at = 0; at < env.size();) {
      const std::size_t end = env.find('\0', at);
      const std::string var = env.substr(at, end == std::string::npos ? std::string::npos : end - at);
      tag_ok = tag_ok || var == want_tag;
      rank_ok = rank_ok || var == want_rank;
      if (end == std::string::npos) break;
      at = end + 1;
    }
    if (tag_ok && rank_ok) return pid_t(std::stoi(name));
  }
  return -1;
}

TEST_F(CommandsMpiTest, TrackWithARankKilledMidRunIsFinishedByTheRerun) {
  std::string tmpl;
  const int frames = 16;
  const std::string s = TrackingSession(frames, &tmpl);
  ASSERT_EQ(Run(0, {"track", s, "--template", tmpl, "--quiet"}), 0) << Log();
  const Files reference = Snapshot(s + "/tracking");
  fs::remove_all(s + "/tracking");

  const std::string tag = std::to_string(::getpid());
  ::setenv("HULLCAP_TEST_TAG", tag.c_str(), 1);  // inherited by mpirun and its ranks
  // One frame per chunk, so rank 1 always holds unfinished frames when it dies.
  const pid_t job = Spawn(Hullcap(3, {"track", s, "--template", tmpl, "--quiet", "--chunk", "1"}), log);
  ::unsetenv("HULLCAP_TEST_TAG");
  const std::string records = s + "/tracking/frame_records";
  pid_t victim = -1;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < give_up) {
    if (victim < 0) victim = FindRank(tag, 1);
    if (victim > 0 && testing::CountFiles(records, ".json") >= 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GT(victim, 0) << Log();
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const int code = Wait(job, std::chrono::seconds(60));
  ASSERT_NE(code, -1) << "the job hung after a rank was killed\n" << Log();
  EXPECT_NE(code, 0) << "mpirun should report the killed rank";
  const int recorded = testing::CountFiles(records, ".json");
  EXPECT_LT(recorded, frames) << "the run finished before the kill: the test proves nothing";
  EXPECT_FALSE(fs::exists(s + "/tracking/tracking.json"));
  // Every frame recorded so far is complete: its pose file is the reference's.
  for (const auto& e : fs::directory_iterator(records)) {
    const std::string name = e.path().filename().string();
    if (name.size() == 11 && name.substr(6) == ".json") {
      EXPECT_TRUE(testing::Slurp(s + "/tracking/" + name) == reference.at(name)) << name;
    }
  }

  ASSERT_EQ(Run(3, {"track", s, "--template", tmpl, "--quiet"}), 0) << Log();
  EXPECT_NE(Log().find(std::to_string(recorded) + " valid from an earlier run"), std::string::npos) << Log();
  ExpectSameFiles(Snapshot(s + "/tracking"), reference, "killed and rerun vs one process");
}

}  // namespace
}  // namespace hullcap::distributed
