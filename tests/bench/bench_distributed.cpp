// Benchmarks of the frame runner (docs/distributed.md):
//   BM_MpiRanks/<ranks>        a CPU-bound single-threaded per-frame stage (the probe) over 48 frames
//                              under `mpirun -np <ranks>`; the time is the RunFrames call as the
//                              coordinator measured it (MPI start-up excluded; it is reported as
//                              the counter startup_s). Compare /1 with /2 for the speed-up.
//   BM_MpiDispatch/<ranks>     400 frames that do nothing, one frame per chunk: the per-frame cost of
//                              handing out chunks and returning records (counter overhead_ms_per_frame).
//   BM_RunnerOverheadPerFrame  in one process: fingerprint, ledger record and output hashing around a
//                              frame that writes one small file, against writing the file directly.
// Run: build-<x>/tests/bench/bench_distributed   (needs distributed_probe and mpirun; as root the
// benchmark passes --allow-run-as-root)
#include "common/atomic_file.h"
#include "studio_app/distributed/frame_runner.h"
#include "tests/distributed/probe_task.h"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace hullcap;
using namespace hullcap::distributed;

std::string Scratch(const std::string& name) {
  const std::string d = (fs::temp_directory_path() / ("hullcap_bench_" + name + "_" + std::to_string(::getpid()))).string();
  return d;
}

std::string SessionFor(const std::string& name, int frames, int cameras, int width, int height) {
  const std::string dir = Scratch(name);
  if (!fs::exists(dir + "/session.json")) {
    testing::ProbeSessionOptions so;
    so.frames = frames;
    so.cameras = cameras;
    so.width = width;
    so.height = height;
    testing::WriteProbeSession(dir, so);
  }
  return dir;
}

nlohmann::json RunProbe(int ranks, const std::string& args, double* total_seconds) {
  const std::string stats = Scratch("stats") + ".json";
  const std::string cmd = std::string(HULLCAP_MPIEXEC) + " --oversubscribe --allow-run-as-root -np " +
                          std::to_string(ranks) + " " + HULLCAP_PROBE + " run " + args + " --recompute --stats " +
                          stats + " > /dev/null";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  *total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) throw std::runtime_error("'" + cmd + "' failed");
  std::ifstream in(stats);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

void BM_MpiRanks(benchmark::State& state) {
  const int ranks = int(state.range(0));
  const std::string dir = SessionFor("cpu", 48, 3, 160, 120);
  double frames = 0, startup = 0, compute = 0;
  for (auto _ : state) {
    double total = 0;
    const nlohmann::json st = RunProbe(ranks, dir + " --rounds 24", &total);
    const double wall = st.at("wall_seconds").get<double>();
    state.SetIterationTime(wall);
    startup += total - wall;
    frames += st.at("tasks")[0].at("computed").get<double>();
    for (const auto& r : st.at("rank_stats")) compute += r.at("compute_seconds").get<double>();
  }
  const double n = double(state.iterations());
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["startup_s"] = startup / n;
  state.counters["compute_ms_per_frame"] = 1e3 * compute / frames;
}
BENCHMARK(BM_MpiRanks)->Arg(1)->Arg(2)->Iterations(3)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_MpiDispatch(benchmark::State& state) {
  const int ranks = int(state.range(0));
  const std::string dir = SessionFor("tiny", 400, 1, 16, 16);
  double overhead = 0, frames = 0;
  for (auto _ : state) {
    double total = 0;
    const nlohmann::json st = RunProbe(ranks, dir + " --rounds 0 --chunk 1", &total);
    const double wall = st.at("wall_seconds").get<double>();
    state.SetIterationTime(wall);
    double compute = 0;
    for (const auto& r : st.at("rank_stats")) compute += r.at("compute_seconds").get<double>();
    overhead += wall * ranks - compute;  // rank-seconds not spent inside run()
    frames += st.at("tasks")[0].at("computed").get<double>();
  }
  state.counters["overhead_ms_per_frame"] = 1e3 * overhead / frames;
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MpiDispatch)->Arg(1)->Arg(2)->Iterations(3)->UseManualTime()->Unit(benchmark::kMillisecond);

// A frame that writes 4 KiB, with and without the runner around it.
void BM_RunnerOverheadPerFrame(benchmark::State& state) {
  const bool with_runner = state.range(0) != 0;
  const std::string dir = Scratch("overhead");
  fs::create_directories(dir + "/out");
  const std::string payload(4096, 'x');
  const int frames = 200;
  std::vector<int> all(frames);
  for (int i = 0; i < frames; ++i) all[i] = i;
  FrameTask task;
  task.stage = "overhead";
  task.base_dir = dir;
  task.ledger_dir = dir + "/out/frame_records";
  task.fingerprint = [](int frame) { return std::to_string(frame); };
  task.run = [&](int frame) {
    FrameOutcome out;
    const std::string path = dir + "/out/" + std::to_string(frame) + ".bin";
    WriteFileAtomically(path, payload);
    out.outputs = {path};
    out.record_json = "{\"frame\":" + std::to_string(frame) + "}";
    return out;
  };
  RunOptions ro;
  ro.mpi = MpiMode::kOff;
  ro.recompute = true;
  ro.progress_seconds = 0;
  for (auto _ : state) {
    if (with_runner) {
      RunFrames(task, all, ro);
    } else {
      for (int f : all) task.run(f);
    }
  }
  state.SetItemsProcessed(state.iterations() * frames);
  fs::remove_all(dir);
}
BENCHMARK(BM_RunnerOverheadPerFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (const char* name : {"cpu", "tiny", "stats"}) {
    std::error_code ec;
    fs::remove_all(Scratch(name), ec);
    fs::remove(Scratch(name) + ".json", ec);
  }
  return 0;
}
