// Recorder throughput with 16 cameras at 640x480 (docs/capture.md "Figures").
//   BM_WriteFramesets/<format>/<fsync>: the raw writer alone, from memory to disk: MB/s and framesets/s
//   BM_RecordSimulatedStudio/<seconds>: 16 in-process Aravis fake cameras at 30 fps through the
//     whole acquisition path (streams, assembly, writer, fsync every 2 s) for 5 s and for 30 s
//     (4.4 GB, beyond what the page cache absorbs quickly): framesets/s, drops, CPU cores.
//   BM_Crc32c, BM_RawToBgr: the per-frame costs on the hot and the conversion path.
// Recordings go to $HULLCAP_BENCH_DIR (default: the system temp folder) and are deleted.
#include "capture/crc32c.h"
#include "capture/pixel_format.h"
#include "capture/recorder.h"
#include "capture/recording_writer.h"
#include "rigs/ring_rig.h"

#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>

namespace {
using namespace hullcap;
using namespace hullcap::capture;
namespace fs = std::filesystem;

std::string BenchDir(const std::string& name) {
  const char* env = std::getenv("HULLCAP_BENCH_DIR");
  const fs::path base = env ? fs::path(env) : fs::temp_directory_path();
  const fs::path p = base / ("hullcap_bench_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

Rig Studio() {
  RingRigOptions o;
  o.width = 640;
  o.height = 480;
  return MakeRingRig(o);
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void BM_WriteFramesets(benchmark::State& state) {
  const PixelFormat format = state.range(0) == 0 ? PixelFormat::kBayerRG8 : PixelFormat::kRGB8;
  const FsyncPolicy fsync = state.range(1) == 0 ? FsyncPolicy::kNone : FsyncPolicy::kInterval;
  const Rig rig = Studio();
  std::vector<RecordingCamera> cams;
  for (const Camera& c : rig.cameras) cams.push_back({c.name, c.serial, c.width, c.height, format});
  std::mt19937 rng(1);
  std::vector<std::vector<std::uint8_t>> data(cams.size());
  for (std::size_t c = 0; c < cams.size(); ++c) {
    data[c].resize(cams[c].PayloadBytes());
    for (auto& b : data[c]) b = std::uint8_t(rng());
  }
  const std::string dir = BenchDir("writer");
  RecordingWriterOptions wo;
  wo.fsync = fsync;
  wo.fsync_interval_s = 1.0;
  std::uint64_t bytes = 0, framesets = 0;
  {
    RecordingWriter writer(dir, rig, cams, {}, wo);
    FramesetToWrite f;
    f.frames.resize(cams.size());
    for (auto _ : state) {
      f.seq = std::int64_t(framesets);
      for (std::size_t c = 0; c < cams.size(); ++c) f.frames[c] = {SlotState::kFilled, data[c].data(), 0, 0, framesets};
      if (writer.Write(f) != WriteStatus::kOk) {
        state.SkipWithError(writer.error().c_str());
        break;
      }
      ++framesets;
    }
    bytes = writer.bytes_written();
    writer.Finish("", "complete");
  }
  fs::remove_all(dir);
  state.counters["MB/s"] = benchmark::Counter(double(bytes) / 1e6, benchmark::Counter::kIsRate);
  state.counters["framesets/s"] = benchmark::Counter(double(framesets), benchmark::Counter::kIsRate);
  state.counters["x_realtime_30fps"] = benchmark::Counter(double(framesets) / 30.0, benchmark::Counter::kIsRate);
  state.SetLabel(std::string(PixelFormatName(format)) + ", fsync " + FsyncPolicyName(fsync));
}
BENCHMARK(BM_WriteFramesets)
    ->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_RecordSimulatedStudio(benchmark::State& state) {
  const Rig rig = Studio();
  for (auto _ : state) {
    RecordOptions o;
    o.out_dir = BenchDir("studio");
    o.rig = rig;
    o.profile.pixel_format = PixelFormat::kBayerRG8;
    o.simulated = true;
    o.simulation.prepared_frames = 30;
    o.simulation.provider = [](int camera, std::uint64_t seq, cv::Mat& out) {
      out = cv::Mat(480, 640, CV_8UC3, cv::Scalar(double(seq * 7 % 255), double(camera * 13), 90));
    };
    o.seconds = double(state.range(0));
    o.writer.fsync = FsyncPolicy::kInterval;
    const double cpu0 = CpuSeconds();
    const RecordResult r = Record(o);
    const double cpu = CpuSeconds() - cpu0;
    fs::remove_all(o.out_dir);
    if (!r.ok()) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    state.counters["framesets/s"] = double(r.framesets_written) / r.seconds;
    state.counters["MB/s"] = r.megabytes_per_s;
    state.counters["min_fps"] = r.stats.min_fps();
    state.counters["dropped"] = double(r.stats.dropped_framesets());
    state.counters["incomplete"] = double(r.stats.framesets.incomplete_kept);
    state.counters["cpu_cores"] = cpu / r.seconds;  // includes preparing the frames
  }
}
BENCHMARK(BM_RecordSimulatedStudio)->Arg(5)->Arg(30)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

void BM_Crc32c(benchmark::State& state) {
  std::vector<std::uint8_t> buf(640 * 480);
  std::mt19937 rng(2);
  for (auto& b : buf) b = std::uint8_t(rng());
  for (auto _ : state)
    benchmark::DoNotOptimize(state.range(0) ? Crc32c(buf.data(), buf.size()) : Crc32cPortable(buf.data(), buf.size()));
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(buf.size()));
  state.SetLabel(state.range(0) ? (Crc32cIsHardwareAccelerated() ? "sse4.2" : "table (no sse4.2)") : "table");
}
BENCHMARK(BM_Crc32c)->Arg(0)->Arg(1);

void BM_RawToBgr(benchmark::State& state) {
  const Demosaic d = Demosaic(state.range(0));
  std::vector<std::uint8_t> raw(640 * 480);
  std::mt19937 rng(3);
  for (auto& b : raw) b = std::uint8_t(rng());
  cv::Mat bgr;
  for (auto _ : state) RawToBgr(raw.data(), 640, 480, PixelFormat::kBayerRG8, bgr, d);
  state.SetLabel(DemosaicName(d));
  state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RawToBgr)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
