// The distributed path end to end: distributed_probe under `mpirun --oversubscribe -np 3` on this
// machine, compared byte for byte with one process; a worker rank killed mid-run and the rerun.
#include "common/atomic_file.h"
#include "studio_app/distributed/frame_ledger.h"
#include "studio_app/distributed/frame_runner.h"
#include "tests/distributed/probe_task.h"
#include "tests/distributed/process_helpers.h"
#include "tests/carve/analytic_scene.h"
#include "tests/distributed/test_dirs.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace hullcap::distributed {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

using testing::Spawn;
using testing::Wait;

std::vector<std::string> MpiRun(int ranks, const std::vector<std::string>& probe_args) {
  std::vector<std::string> a{HULLCAP_MPIEXEC, "--oversubscribe", "--allow-run-as-root", "-np", std::to_string(ranks),
                             HULLCAP_PROBE};
  a.insert(a.end(), probe_args.begin(), probe_args.end());
  return a;
}

class MpiRunTest : public ::testing::Test {
 protected:
  // A session, and the probe stage's outputs of one process as the reference.
  void Make(const std::string& dir, int frames) {
    testing::ProbeSessionOptions so;
    so.frames = frames;
    testing::WriteProbeSession(dir, so);
    auto session = std::make_shared<const Session>(Session::Open(dir));
    RunOptions ro;
    ro.mpi = MpiMode::kOff;
    ro.progress_seconds = 0;
    std::vector<int> all;
    for (int f = 0; f < frames; ++f) all.push_back(f);
    RunFrames(testing::MakeProbeTask(session, {}), all, ro);
    references[dir] = testing::Snapshot(dir + "/probe");
    fs::remove_all(dir + "/probe");
  }
  int Run(int ranks, const std::vector<std::string>& args, int timeout_s = 60) {
    return Wait(Spawn(MpiRun(ranks, args), log), std::chrono::seconds(timeout_s));
  }
  std::string Log() const { return testing::Slurp(log); }
  nlohmann::json Stats() const { return nlohmann::json::parse(testing::Slurp(tmp / "stats.json")); }

  ScratchDir tmp{"mpi_run"};
  std::string log = tmp / "mpirun.log";
  std::map<std::string, std::map<std::string, std::string>> references;
};

TEST_F(MpiRunTest, ThreeRanksWriteWhatOneProcessWrites) {
  const std::string a = tmp / "a", b = tmp / "b";
  Make(a, 30);
  Make(b, 7);
  // Two sessions pooled into one job: dynamic chunks, rank 0 computing too.
  ASSERT_EQ(Run(3, {"run", a, b, "--sleep-ms", "5", "--stats", tmp / "stats.json"}), 0) << Log();
  EXPECT_EQ(testing::Snapshot(a + "/probe"), references[a]);
  EXPECT_EQ(testing::Snapshot(b + "/probe"), references[b]);
  nlohmann::json st = Stats();
  EXPECT_TRUE(st.at("used_mpi").get<bool>());
  EXPECT_EQ(st.at("ranks"), 3);
  int computed = 0;
  for (const auto& r : st.at("rank_stats")) {
    computed += r.at("frames_computed").get<int>();
    EXPECT_EQ(r.at("threads"), 1) << "3 ranks share 2 cores: one thread each";
  }
  EXPECT_EQ(computed, 37);
  EXPECT_EQ(st.at("tasks")[0].at("computed"), 30);

  // A rerun finds everything valid and rebuilds the same summaries.
  ASSERT_EQ(Run(3, {"run", a, b, "--stats", tmp / "stats.json"}), 0) << Log();
  st = Stats();
  EXPECT_EQ(st.at("tasks")[0].at("reused"), 30);
  EXPECT_EQ(st.at("tasks")[1].at("reused"), 7);
  EXPECT_EQ(testing::Snapshot(a + "/probe"), references[a]);

  // Rank 0 only coordinating, fixed chunks, no prefetch: still the same bytes, and rank 0 computes nothing.
  fs::remove_all(a + "/probe");
  ASSERT_EQ(Run(3, {"run", a, "--no-coordinator-work", "--no-prefetch", "--chunk", "4", "--stats",
                    tmp / "stats.json"}),
            0)
      << Log();
  EXPECT_EQ(testing::Snapshot(a + "/probe"), references[a]);
  st = Stats();
  EXPECT_EQ(st.at("rank_stats")[0].at("frames_computed"), 0);
  EXPECT_EQ(st.at("rank_stats")[1].at("frames_computed").get<int>() + st.at("rank_stats")[2].at("frames_computed").get<int>(), 30);
}

TEST_F(MpiRunTest, WithoutMpirunTheProgramRunsAloneOrAsASingleton) {
  const std::string a = tmp / "a";
  Make(a, 6);
  for (const char* mode : {"auto", "on"}) {
    fs::remove_all(a + "/probe");
    ASSERT_EQ(Wait(Spawn({HULLCAP_PROBE, "run", a, "--mpi", mode, "--stats", tmp / "stats.json"}, log),
                   std::chrono::seconds(60)),
              0)
        << Log();
    EXPECT_EQ(testing::Snapshot(a + "/probe"), references[a]) << mode;
    EXPECT_EQ(Stats().at("used_mpi").get<bool>(), std::string(mode) == "on");
  }
}

TEST_F(MpiRunTest, AKilledWorkerLeavesValidFramesAndARerunFinishes) {
  const std::string a = tmp / "a";
  const int frames = 40;
  Make(a, frames);
  const std::string records = a + "/probe/frame_records";
  fs::create_directories(tmp / "pids");
  const pid_t job = Spawn(MpiRun(3, {"run", a, "--sleep-ms", "60", "--pid-dir", tmp / "pids"}), log);
  // Wait until a few frames are recorded and rank 1 is known, then kill rank 1.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while ((testing::CountFiles(records, ".json") < 5 || !fs::exists(tmp / "pids/rank1.pid")) &&
         std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(tmp / "pids/rank1.pid")) << Log();
  const pid_t victim = std::stoi(testing::Slurp(tmp / "pids/rank1.pid"));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const int code = Wait(job, std::chrono::seconds(60));
  EXPECT_NE(code, 0) << "mpirun should report the killed rank";
  ASSERT_NE(code, -1) << "the job hung after a rank was killed\n" << Log();

  // Every recorded frame is complete and equal to the reference; the rest are missing.
  auto session = std::make_shared<const Session>(Session::Open(a));
  const FrameTask task = testing::MakeProbeTask(session, {});
  int recorded = 0;
  for (int f = 0; f < frames; ++f) {
    LedgerEntry e;
    if (CheckLedgerEntry(task, f, task.fingerprint(f), &e).empty()) {
      ++recorded;
      char name[32];
      std::snprintf(name, sizeof name, "%06d.bin", f);
      EXPECT_EQ(testing::Slurp(a + "/probe/" + name), references[a].at(name)) << "frame " << f;
    }
  }
  EXPECT_GE(recorded, 5);
  EXPECT_LT(recorded, frames) << "the run finished before the kill: the test proves nothing";
  EXPECT_FALSE(fs::exists(a + "/probe/probe.json"));

  // The same command again computes exactly the missing frames and ends as one process would.
  ASSERT_EQ(Run(3, {"run", a, "--stats", tmp / "stats.json"}), 0) << Log();
  const nlohmann::json st = Stats();
  EXPECT_EQ(st.at("tasks")[0].at("reused"), recorded);
  EXPECT_EQ(st.at("tasks")[0].at("computed"), frames - recorded);
  EXPECT_EQ(testing::Snapshot(a + "/probe"), references[a]);  // leftover temporaries swept too
}

// The product command: `hullcap batch --stages digest,carve` over 3 ranks writes what one process
// writes: the digest byte for byte (every frame flagged here: the session has silhouettes only), the
// hulls as `hullcap carve` writes them (carve.json up to its wall-clock timing fields).
TEST_F(MpiRunTest, HullcapBatchUnderMpirunMatchesHullcapCarveAndOneProcess) {
  const auto& cache = hullcap::testing::RingRayCache(160, 120);
  const Rig& rig = cache.rig();
  const std::string s = tmp / "carve";
  const int frames = 6;
  SessionInfo info;
  info.frame_count = frames;
  SessionWriter(s, info, rig).Finish();
  for (int f = 0; f < frames; ++f) {
    hullcap::testing::Shape shape;
    shape.parts.push_back(hullcap::testing::Primitive::Sphere({0.08 * f, 0.0, 1.0}, 0.3));
    shape.parts.push_back(hullcap::testing::Primitive::Capsule({0.0, 0.05 * f, 0.2}, {0.0, 0.0, 0.8}, 0.12));
    const std::vector<cv::Mat> masks = cache.Render(shape);
    for (int c = 0; c < rig.CameraCount(); ++c) {
      if (f == 3 && c == 5) continue;  // a missing silhouette: frame 3 is flagged
      const std::string folder = s + "/silhouettes/" + rig.cameras[c].name;
      fs::create_directories(folder);
      char name[16];
      std::snprintf(name, sizeof name, "/%06d.png", f);
      ASSERT_TRUE(cv::imwrite(folder + name, masks[c]));
    }
  }
  ASSERT_EQ(Wait(Spawn({HULLCAP_EXE, "carve", s, "--voxel", "0.03"}, log), std::chrono::seconds(120)), 0) << Log();
  ASSERT_EQ(Wait(Spawn({HULLCAP_EXE, "batch", s, "--stages", "digest", "--quiet"}, log), std::chrono::seconds(60)), 0)
      << Log();
  auto reference = testing::Snapshot(s + "/hulls");
  const auto digest_reference = testing::Snapshot(s + "/digest");
  ASSERT_TRUE(digest_reference.count("digest.json")) << Log();
  fs::rename(s + "/hulls", tmp / "hulls_reference");
  fs::rename(s + "/digest", tmp / "digest_reference");
  std::vector<std::string> args = MpiRun(3, {});
  args.back() = HULLCAP_EXE;  // in place of the probe
  for (const std::string& x : {std::string("batch"), s, std::string("--stages"), std::string("digest,carve"),
                               std::string("--voxel"), std::string("0.03")})
    args.push_back(x);
  ASSERT_EQ(Wait(Spawn(args, log), std::chrono::seconds(120)), 0) << Log();
  EXPECT_NE(Log().find("3 ranks (MPI)"), std::string::npos) << Log();
  EXPECT_EQ(testing::Snapshot(s + "/digest"), digest_reference);
  auto batch = testing::Snapshot(s + "/hulls");
  // Both runs keep frame records; carve's hold the frames' wall-clock timings, so they are left out.
  for (auto* files : {&batch, &reference})
    for (auto it = files->begin(); it != files->end();)
      it = it->first.rfind("frame_records/", 0) == 0 ? files->erase(it) : std::next(it);
  // Timings differ between any two runs; everything else is equal.
  auto untimed = [](const std::string& text) {
    nlohmann::json j = nlohmann::json::parse(text);
    for (auto& f : j.at("frames"))
      for (const char* t : {"carve_ms", "surface_ms", "mesh_ms"}) f.erase(t);
    return j;
  };
  ASSERT_TRUE(reference.count("carve.json"));
  ASSERT_TRUE(batch.count("carve.json")) << Log();
  EXPECT_EQ(untimed(batch.at("carve.json")), untimed(reference.at("carve.json")));
  EXPECT_EQ(untimed(batch.at("carve.json")).at("frames_flagged"), 1);
  reference.erase("carve.json");
  batch.erase("carve.json");
  EXPECT_EQ(batch.size(), reference.size());
  for (const auto& [name, bytes] : reference) {
    ASSERT_TRUE(batch.count(name)) << name << " missing from the batch output";
    EXPECT_TRUE(batch.at(name) == bytes) << name << " differs";
  }
}

}  // namespace
}  // namespace hullcap::distributed
