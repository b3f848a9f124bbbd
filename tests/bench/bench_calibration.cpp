// Run time of the rig calibration (docs/calibration.md): board rendering and detection per view, and the
// whole calibration (intrinsics, pose graph, bundle adjustment) of 16 simulated cameras. Each calibration
// run also reports its accuracy against the true rig as counters (focal %, principal point px,
// rotation deg, centre mm, RMS px): world frame from the floor board, no alignment.
//   bench_calibration --benchmark_filter=Calibrate
#include "rigs/calibration/rig_calibration.h"
#include "rigs/calibration/rig_comparison.h"
#include "rigs/ring_rig.h"
#include "sim/boards/board_placements.h"
#include "sim/boards/board_renderer.h"

#include <benchmark/benchmark.h>
#include <tbb/parallel_for.h>

#include <map>
#include <memory>

namespace hullcap {
namespace {

CalibrationBoard ToBoard(const sim::CharucoBoardSpec& s) {
  CalibrationBoard b;
  b.dictionary = s.dictionary;
  b.squares_x = s.squares_x;
  b.squares_y = s.squares_y;
  b.square_length = s.square_length;
  b.marker_length = s.marker_length;
  return b;
}

struct Fixture {
  Rig truth;
  sim::CharucoBoardSpec spec;
  BoardObservations obs;
  FloorFrames floor;
};

// Rendered and detected once per (width, placements).
const Fixture& GetFixture(int width, int held) {
  static std::map<std::pair<int, int>, std::unique_ptr<Fixture>> cache;
  auto& slot = cache[{width, held}];
  if (slot) return *slot;
  slot = std::make_unique<Fixture>();
  RingRigOptions ro;
  ro.width = width;
  ro.height = width == 640 ? 480 : 1024;
  slot->truth = MakeRingRig(ro);
  sim::BoardPlacementOptions po;
  po.held_count = held;
  po.seed = 3;
  const auto placements = sim::MakeBoardPlacements(slot->truth, slot->spec, po);
  slot->floor = FloorFrames(0);
  for (std::size_t f = 1; f < placements.size(); ++f)
    if (placements[f].on_floor) slot->floor.others.push_back(int(f));
  const sim::BoardRenderer renderer(slot->spec, {});
  const BoardDetector detector(ToBoard(slot->spec));
  slot->obs.views.assign(16, std::vector<BoardDetection>(placements.size()));
  tbb::parallel_for(0, slot->truth.CameraCount(), [&](int c) {
    const cv::Mat backdrop = sim::PlainBackdrop(slot->truth.cameras[c]);
    for (std::size_t f = 0; f < placements.size(); ++f) {
      sim::BoardRenderStats st;
      const cv::Mat img = renderer.Render(slot->truth.cameras[c], placements[f].world_from_board, backdrop, f * 131 + c, &st);
      if (st.pixels_on_board > 0) slot->obs.views[c][f] = detector.Detect(img);
    }
  });
  return *slot;
}

void BM_RenderBoardView(benchmark::State& state) {
  RingRigOptions ro;
  ro.width = int(state.range(0));
  ro.height = ro.width == 640 ? 480 : 1024;
  const Rig rig = MakeRingRig(ro);
  sim::CharucoBoardSpec spec;
  sim::BoardPlacementOptions po;
  po.held_count = 1;
  po.floor_board = false;
  const auto placement = sim::MakeBoardPlacements(rig, spec, po)[0];
  // Placement 0 of seed 1 faces camera 1.
  const sim::BoardRenderer renderer(spec, {});
  const cv::Mat backdrop = sim::PlainBackdrop(rig.cameras[1]);
  for (auto _ : state) {
    cv::Mat img = renderer.Render(rig.cameras[1], placement.world_from_board, backdrop, 1);
    benchmark::DoNotOptimize(img.data);
  }
}
BENCHMARK(BM_RenderBoardView)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

void BM_DetectBoard(benchmark::State& state) {
  RingRigOptions ro;
  ro.width = int(state.range(0));
  ro.height = ro.width == 640 ? 480 : 1024;
  const Rig rig = MakeRingRig(ro);
  sim::CharucoBoardSpec spec;
  sim::BoardPlacementOptions po;
  po.held_count = 1;
  po.floor_board = false;
  const auto placement = sim::MakeBoardPlacements(rig, spec, po)[0];
  const cv::Mat img = sim::BoardRenderer(spec, {}).Render(rig.cameras[1], placement.world_from_board, cv::Mat(), 1);
  const BoardDetector detector(ToBoard(spec));
  int corners = 0;
  for (auto _ : state) corners = detector.Detect(img).size();
  state.counters["corners"] = corners;
}
BENCHMARK(BM_DetectBoard)->Arg(640)->Arg(1280)->Unit(benchmark::kMillisecond);

// Whole calibration from detections: args = image width, held board placements.
void BM_CalibrateRig(benchmark::State& state) {
  const Fixture& fx = GetFixture(int(state.range(0)), int(state.range(1)));
  Rig nominal = fx.truth;
  for (Camera& c : nominal.cameras) c.dist = {0, 0, 0, 0, 0};
  RigCalibrationResult r;
  for (auto _ : state) r = CalibrateRig(nominal, ToBoard(fx.spec), fx.obs, fx.floor, {});
  if (r.status != RigCalibrationStatus::kOk) {
    state.SkipWithError(r.message.c_str());
    return;
  }
  const RigDifference d = CompareRigs(r.rig, fx.truth);
  double worst_rms = 0;
  for (const auto& c : r.cameras) worst_rms = std::max(worst_rms, c.rms_px);
  state.counters["focal_pct"] = 100 * d.worst.focal_rel;
  state.counters["pp_px"] = d.worst.principal_px;
  state.counters["rot_deg"] = d.worst.rotation_deg;
  state.counters["centre_mm"] = 1000 * d.worst.centre_m;
  state.counters["rms_px"] = r.rms_px;
  state.counters["cam_rms_px"] = worst_rms;
  int corners = 0;
  for (const auto& c : r.cameras) corners += c.corners_used;
  state.counters["corners"] = corners;
}
BENCHMARK(BM_CalibrateRig)->Args({640, 72})->Args({1280, 72})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace hullcap

BENCHMARK_MAIN();
