// The template builder on simulated scans: accuracy per body and joint against the simulator's
// ground truth, on hulls carved (carve/carve_frameset.h, 5 mm) from the simulator's true
// silhouettes of a 16-camera ring, and on the true occupancy (sim::TrueOccupancy) for comparison;
// both with the carver's surface points (ExtractSurface). Plus the speed of the build.
//
//   bench_template --accuracy                       7 bodies, 1280x1024 cameras, 5 mm voxels
//   bench_template --accuracy --width 640 --voxel 0.005
//   bench_template                                  build speed (Google Benchmark flags apply)
#include "carve/carve_frameset.h"
#include "carve/hull_surface.h"
#include "rigs/ring_rig.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"
#include "skeleton/humanoid.h"
#include "skeleton/template_builder.h"
#include "tests/skeleton/scan_truth.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <vector>

namespace hullcap {
namespace {

struct BenchScan {
  testing::TrueScan truth;   // pose, joint truth, skin mesh; hull = true occupancy
  OccupancyGrid carved;      // the carver's hull from the true silhouettes
  SurfaceCloud carved_surface, true_surface;
  double carve_ms = 0;
};

Rig StudioRig(int width) {
  RingRigOptions o;
  o.width = width;
  o.height = width == 1280 ? 1024 : width * 3 / 4;  // 1280x1024, 640x480 or 320x240
  return MakeRingRig(o);
}

BenchScan MakeScan(const sim::Performer& performer, const Rig& rig, double voxel) {
  BenchScan s;
  const sim::SimPose pose = sim::MotionPose(sim::Motion::kScanPose, performer, 0);
  s.truth.pose = pose;
  s.truth.truth = performer.Truth(pose);
  s.truth.mesh = performer.PosedMesh(pose);
  s.truth.hull.grid = VoxelGrid::Over(rig.capture_volume, voxel);
  s.truth.hull.occupied = sim::TrueOccupancy(s.truth.mesh, s.truth.hull.grid);
  s.true_surface = ExtractSurface(s.truth.hull);

  sim::StudioOptions studio;
  studio.noise_sigma = 0;
  const sim::StudioRenderer renderer(rig, studio);
  std::vector<cv::Mat> masks;
  for (const sim::RenderedView& v : renderer.RenderFrameset(performer, pose, 1)) masks.push_back(v.true_mask);
  CarveOptions co;
  co.voxel_size = voxel;
  co.mesh = false;
  const auto t0 = std::chrono::steady_clock::now();
  CarveResult r = CarveFrameset(rig, masks, co);
  s.carve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (r.status != CarveStatus::kOk) std::printf("  carve: %s\n", r.reason.c_str());
  s.carved = std::move(r.occupancy);
  s.carved_surface = std::move(r.surface);
  return s;
}

struct Outcome {
  bool ok = false;
  std::string reason;
  testing::TemplateAccuracy a;
  double height = 0;
};

Outcome Evaluate(const sim::Performer& performer, const testing::TrueScan& truth, const OccupancyGrid& hull,
                 const SurfaceCloud& surface) {
  Outcome o;
  const TemplateBuildResult r = BuildTemplateFromScan(hull, surface.points, surface.normals);
  o.ok = r.ok();
  o.reason = r.reason;
  o.height = r.height;
  if (o.ok) o.a = testing::CompareWithTruth(r.body_template, performer, truth);
  return o;
}

int RunAccuracy(int width, double voxel) {
  const Rig rig = StudioRig(width);
  const std::vector<std::pair<double, double>> bodies = {{1.55, 0.0}, {1.65, 0.25}, {1.75, 0.5}, {1.85, 0.75},
                                                         {1.95, 1.0}, {1.55, 1.0},  {1.95, 0.0}};
  std::printf("template builder accuracy: %d cameras %dx%d, %.1f mm voxels; carved = CarveFrameset on the true "
              "silhouettes, true = TrueOccupancy; surface points from ExtractSurface\n",
              rig.CameraCount(), rig.cameras[0].width, rig.cameras[0].height, voxel * 1000);
  std::printf("errors in cm: joint = |built centre - true centre|, bone = |built length - true length|; "
              "seg = %% of surface points on the right segment (by true segment)\n");
  double sum_joint[2] = {0, 0}, sum_bone[2] = {0, 0}, sum_seg[2] = {0, 0}, worst[2] = {0, 0};
  int n_ok[2] = {0, 0};
  for (const auto& [height, build] : bodies) {
    sim::PerformerOptions po;
    po.height = height;
    po.build = build;
    po.seed = 7;
    const sim::Performer performer(po);
    const BenchScan s = MakeScan(performer, rig, voxel);
    const Outcome o[2] = {Evaluate(performer, s.truth, s.carved, s.carved_surface),
                          Evaluate(performer, s.truth, s.truth.hull, s.true_surface)};
    std::printf("\nbody %.2f m, build %.2f (carve %.0f ms)\n", height, build, s.carve_ms);
    for (int k = 0; k < 2; ++k)
      if (!o[k].ok) std::printf("  %s hull: not usable: %s\n", k ? "true" : "carved", o[k].reason.c_str());
    if (!o[0].ok || !o[1].ok) continue;
    std::printf("  %-14s | %7s %7s | %7s %7s | %6s %6s\n", "joint", "joint c", "joint t", "bone c", "bone t", "seg c",
                "seg t");
    for (int j = 0; j < kHumanoidJointCount; ++j)
      std::printf("  %-14s | %7.2f %7.2f | %7.2f %7.2f | %6.1f %6.1f\n", HumanoidJointName(HumanoidJoint(j)),
                  100 * o[0].a.joint_error[j], 100 * o[1].a.joint_error[j], 100 * o[0].a.bone_error[j],
                  100 * o[1].a.bone_error[j], 100 * o[0].a.segment_correct_per[j], 100 * o[1].a.segment_correct_per[j]);
    std::printf("  %-14s | %7.2f %7.2f | %7.2f %7.2f | %6.1f %6.1f\n", "mean / all", 100 * o[0].a.joint_mean,
                100 * o[1].a.joint_mean, 100 * o[0].a.bone_mean, 100 * o[1].a.bone_mean, 100 * o[0].a.segment_correct,
                100 * o[1].a.segment_correct);
    std::printf("  %-14s | %7.2f %7.2f | %7.2f %7.2f |\n", "max", 100 * o[0].a.joint_max, 100 * o[1].a.joint_max,
                100 * o[0].a.bone_max, 100 * o[1].a.bone_max);
    std::printf("  height found: carved %.3f m, true %.3f m (simulated %.3f m)\n", o[0].height, o[1].height, height);
    for (int k = 0; k < 2; ++k) {
      ++n_ok[k];
      sum_joint[k] += o[k].a.joint_mean;
      sum_bone[k] += o[k].a.bone_mean;
      sum_seg[k] += o[k].a.segment_correct;
      worst[k] = std::max(worst[k], o[k].a.joint_max);
    }
  }
  std::printf("\nover the bodies      | carved (%d usable) | true (%d usable)\n", n_ok[0], n_ok[1]);
  for (int k = 0; k < 2; ++k) n_ok[k] = std::max(1, n_ok[k]);
  std::printf("joint mean, cm       | %8.2f          | %8.2f\n", 100 * sum_joint[0] / n_ok[0], 100 * sum_joint[1] / n_ok[1]);
  std::printf("joint worst, cm      | %8.2f          | %8.2f\n", 100 * worst[0], 100 * worst[1]);
  std::printf("bone mean, cm        | %8.2f          | %8.2f\n", 100 * sum_bone[0] / n_ok[0], 100 * sum_bone[1] / n_ok[1]);
  std::printf("segments right, %%    | %8.1f          | %8.1f\n", 100 * sum_seg[0] / n_ok[0], 100 * sum_seg[1] / n_ok[1]);
  return 0;
}

// Speed of BuildTemplateFromScan on a carved 5 mm hull of the default performer (640x480 ring).
void BM_BuildTemplate(benchmark::State& state) {
  static const sim::Performer performer{sim::PerformerOptions{}};
  static const BenchScan scan = MakeScan(performer, StudioRig(640), 0.005);
  for (auto _ : state) {
    const TemplateBuildResult r = BuildTemplateFromScan(scan.carved, scan.carved_surface.points, scan.carved_surface.normals);
    if (!r.ok()) state.SkipWithError(r.reason.c_str());
    benchmark::DoNotOptimize(r.body_template.surface.size());
  }
  state.counters["points"] = double(scan.carved_surface.size());
}
BENCHMARK(BM_BuildTemplate)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hullcap

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--accuracy") == 0) {
      int width = 1280;
      double voxel = 0.005;
      for (int k = 1; k + 1 < argc; ++k) {
        if (std::strcmp(argv[k], "--width") == 0) width = std::atoi(argv[k + 1]);
        if (std::strcmp(argv[k], "--voxel") == 0) voxel = std::atof(argv[k + 1]);
      }
      if (width != 1280 && width != 640 && width != 320) {
        std::fprintf(stderr, "bench_template: --width must be 1280, 640 or 320\n");
        return 2;
      }
      return hullcap::RunAccuracy(width, voxel);
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
