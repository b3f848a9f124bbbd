// Speed of the simulated studio: one 16-camera frameset, the skin, true occupancy.
//   build-*/tests/bench/bench_sim [--benchmark_filter=Frameset]
// Wall-clock time (UseRealTime): rendering is parallel over cameras.
#include "rigs/ring_rig.h"
#include "rigs/voxel_grid.h"
#include "sim/closed_surface.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

namespace {

using namespace hullcap;
using namespace hullcap::sim;

// CPU seconds used by the whole process (all threads): on a loaded machine wall time is not
// telling, process CPU time per iteration divided by the core count is the idle-machine wall time.
double ProcessCpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

const Performer& SharedPerformer() {
  static const Performer p{PerformerOptions{}};
  return p;
}

Rig Ring(int w, int h) {
  RingRigOptions o;
  o.width = w;
  o.height = h;
  return MakeRingRig(o);
}

// One 16-camera frameset (images + true masks), per-camera caches already built.
void BM_Frameset(benchmark::State& state) {
  const Rig rig = Ring(int(state.range(0)), int(state.range(1)));
  StudioOptions so;
  so.motion_blur_samples = 0;
  const StudioRenderer renderer(rig, so);
  const Performer& p = SharedPerformer();
  renderer.RenderFrameset(p, p.RestPose(), 0);  // builds the per-camera caches
  int frame = 0;
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    const SimPose pose = MotionPose(Motion::kGestures, p, 30 + (frame++ % 100));
    benchmark::DoNotOptimize(renderer.RenderFrameset(p, pose, std::uint64_t(frame)));
  }
  state.counters["process_cpu_s"] = (ProcessCpuSeconds() - cpu0) / double(state.iterations());
  state.counters["cameras"] = rig.CameraCount();
  state.counters["triangles"] = double(p.Triangles().size());
}
BENCHMARK(BM_Frameset)->Args({640, 480})->Args({1280, 1024})->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with 3-sample motion blur.
void BM_FramesetMotionBlur(benchmark::State& state) {
  const Rig rig = Ring(int(state.range(0)), int(state.range(1)));
  const StudioRenderer renderer(rig, StudioOptions{});
  const Performer& p = SharedPerformer();
  renderer.RenderFrameset(p, p.RestPose(), 0);
  int frame = 0;
  for (auto _ : state) {
    const double t = (30 + (frame++ % 100)) / 30.0;
    std::vector<SimPose> poses;
    for (int i = 0; i < 3; ++i) poses.push_back(MotionPoseAt(Motion::kGestures, p, t + (i - 1) / 120.0));
    benchmark::DoNotOptimize(renderer.RenderFramesetShutter(p, poses, std::uint64_t(frame)));
  }
}
BENCHMARK(BM_FramesetMotionBlur)->Args({640, 480})->Unit(benchmark::kMillisecond)->UseRealTime();

// Per-camera caches (undistorted pixel coordinates, empty studio): once per renderer.
void BM_CameraCaches(benchmark::State& state) {
  const Rig rig = Ring(int(state.range(0)), int(state.range(1)));
  const Performer& p = SharedPerformer();
  for (auto _ : state) {
    const StudioRenderer renderer(rig, StudioOptions{});
    benchmark::DoNotOptimize(renderer.RenderFrameset(p, p.RestPose(), 0));
  }
}
BENCHMARK(BM_CameraCaches)->Args({640, 480})->Args({1280, 1024})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

void BM_BuildPerformer(benchmark::State& state) {
  PerformerOptions o;
  o.mesh_cell = state.range(0) / 1000.0;
  std::size_t triangles = 0;
  for (auto _ : state) triangles = Performer(o).Triangles().size();
  state.counters["triangles"] = double(triangles);
}
BENCHMARK(BM_BuildPerformer)->Arg(7)->Arg(9)->Arg(12)->Unit(benchmark::kMillisecond)->UseRealTime();

// Skin figures for a body shape: height (cm) and build (tenths); counters, not speed.
void BM_BodyShape(benchmark::State& state) {
  PerformerOptions o;
  o.height = state.range(0) / 100.0;
  o.build = state.range(1) / 10.0;
  MeshCheck c;
  double cell = 0;
  for (auto _ : state) {
    const Performer p(o);
    c = CheckMesh(p.PosedMesh(p.RestPose()));
    cell = p.MeshCell();
  }
  state.counters["triangles"] = double(c.triangles);
  state.counters["volume_L"] = 1000 * c.signed_volume;
  state.counters["area_m2"] = c.area;
  state.counters["euler"] = double(c.euler);
  state.counters["watertight"] = c.Watertight();
  state.counters["cell_mm"] = 1000 * cell;
}
BENCHMARK(BM_BodyShape)->ArgsProduct({{150, 175, 200}, {0, 4, 10}})->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_PosedMesh(benchmark::State& state) {
  const Performer& p = SharedPerformer();
  int frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(p.PosedMesh(MotionPose(Motion::kWalkPath, p, frame++ % 150)));
}
BENCHMARK(BM_PosedMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_TrueOccupancy(benchmark::State& state) {
  const Performer& p = SharedPerformer();
  const VoxelGrid grid = VoxelGrid::Over(CaptureVolume{}, state.range(0) / 1000.0);
  const TriangleMesh mesh = p.PosedMesh(MotionPose(Motion::kGestures, p, 60));
  for (auto _ : state) benchmark::DoNotOptimize(TrueOccupancy(mesh, grid));
  state.counters["voxels"] = double(grid.Count());
}
BENCHMARK(BM_TrueOccupancy)->Arg(10)->Arg(5)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
