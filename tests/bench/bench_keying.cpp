// Keying speed in megapixels per second (items_per_second = pixels/s) on the synthetic studio at
// 640x480: the raw per-pixel kernel, the clean-up, one frame, and a 16-camera frameset.
//   build-*/tests/bench/bench_keying --benchmark_counters_tabular=true
#include "capture/keying/key_frame.h"
#include "tests/keying/synthetic_studio.h"

#include <benchmark/benchmark.h>

#include <memory>

namespace {
using namespace hullcap::keying;
using namespace hullcap::keying::testing;

struct Fixture {
  SyntheticStudioOptions so;
  std::vector<KeyerModel> models;
  std::vector<cv::Mat> images;
  KeyerModel chroma_only;
  Fixture() {
    so.width = 640;
    so.height = 480;
    for (int cam = 0; cam < 16; ++cam) {
      so.figure_x = 0.3 + 0.025 * cam;
      const CleanPlateStats stats =
          ComputeCleanPlateStats("cam" + std::to_string(cam), so.width, so.height, RenderSyntheticCleanPlates(so, 20, 100 * cam));
      models.push_back(KeyerModel::Build("cam" + std::to_string(cam), so.width, so.height, stats, KeyerOptions()));
      images.push_back(RenderSyntheticView(so, 7 + cam).image);
    }
    chroma_only = KeyerModel::Build("camC", so.width, so.height, CleanPlateStats{}, KeyerOptions());
  }
  double Pixels() const { return double(so.width) * so.height; }
};
Fixture& F() {
  static Fixture f;
  return f;
}

void BM_KernelOneCore(benchmark::State& state) {
  Fixture& f = F();
  cv::Mat raw(f.so.height, f.so.width, CV_8UC1);
  for (auto _ : state) benchmark::DoNotOptimize(KeyRaw(f.models[0], f.images[0], &raw, false));
  state.SetItemsProcessed(std::int64_t(state.iterations() * f.Pixels()));
}
BENCHMARK(BM_KernelOneCore)->Unit(benchmark::kMillisecond);

void BM_KernelChromaOnlyOneCore(benchmark::State& state) {
  Fixture& f = F();
  cv::Mat raw(f.so.height, f.so.width, CV_8UC1);
  for (auto _ : state) benchmark::DoNotOptimize(KeyRaw(f.chroma_only, f.images[0], &raw, false));
  state.SetItemsProcessed(std::int64_t(state.iterations() * f.Pixels()));
}
BENCHMARK(BM_KernelChromaOnlyOneCore)->Unit(benchmark::kMillisecond);

void BM_CleanupOneCore(benchmark::State& state) {
  Fixture& f = F();
  cv::Mat raw(f.so.height, f.so.width, CV_8UC1), out;
  KeyRaw(f.models[0], f.images[0], &raw, false);
  CleanupScratch scratch;
  for (auto _ : state) benchmark::DoNotOptimize(CleanupMask(raw, KeyerOptions().cleanup, &out, &scratch));
  state.SetItemsProcessed(std::int64_t(state.iterations() * f.Pixels()));
}
BENCHMARK(BM_CleanupOneCore)->Unit(benchmark::kMillisecond);

void BM_KeyFrameOneCore(benchmark::State& state) {
  Fixture& f = F();
  KeyScratch scratch;
  KeyFrameOptions o;
  o.parallel_rows = false;
  for (auto _ : state) benchmark::DoNotOptimize(KeyFrame(f.models[0], f.images[0], o, &scratch));
  state.SetItemsProcessed(std::int64_t(state.iterations() * f.Pixels()));
}
BENCHMARK(BM_KeyFrameOneCore)->Unit(benchmark::kMillisecond);

void BM_KeyFrameRowParallel(benchmark::State& state) {
  Fixture& f = F();
  for (auto _ : state) benchmark::DoNotOptimize(KeyFrame(f.models[0], f.images[0]));
  state.SetItemsProcessed(std::int64_t(state.iterations() * f.Pixels()));
}
BENCHMARK(BM_KeyFrameRowParallel)->Unit(benchmark::kMillisecond)->UseRealTime();

// The target: a 16 x 640x480 frameset on all cores (the machine has 2).
void BM_KeyFrameset16(benchmark::State& state) {
  Fixture& f = F();
  for (auto _ : state) benchmark::DoNotOptimize(KeyFrameset(f.models, f.images));
  state.SetItemsProcessed(std::int64_t(state.iterations() * 16 * f.Pixels()));
}
BENCHMARK(BM_KeyFrameset16)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
