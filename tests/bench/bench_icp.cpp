// Speed of the hierarchical ICP per frame on hulls carved at 1 cm from the simulated studio's 16 true
// silhouettes (640 x 480), with the ground-truth template of the scan pose (docs/icp.md, "Speed").
//
//   build/tests/bench/bench_icp --benchmark_counters_tabular=true
//
// BM_FitFrame: one frame at a time on one thread (latency). BM_FitFramesParallel/2: frames spread over
// 2 threads, as `hullcap track` runs them; ms_per_frame is wall time / frames (throughput).
// BM_FitSession/<session>/<recovery>: the same over every frame of a carved session on disk with a
// template file, when HULLCAP_BENCH_TEMPLATE names the template and HULLCAP_BENCH_SESSIONS the
// sessions (separated by ':'); each session twice, side by side: limb_recovery (the default) and
// root_search (limb_recovery_starts = 0: every poor frame searched again from every root start).
// poor_frames counts the frames flagged, each of which pays for its recovery
// (scripts/measure-tracking-corpus.sh makes such sessions).
#include "carve/carve_frameset.h"
#include "icp/hierarchical_icp.h"
#include "icp/icp_model.h"
#include "tests/support/pcl_baseline.h"
#include "icp/track_session.h"
#include "session/session.h"
#include "skeleton/template_io.h"
#include "rigs/ring_rig.h"
#include "sim/studio_renderer.h"
#include "tests/bench/icp_bench_support.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

using namespace hullcap;

namespace {

struct Scene {
  std::unique_ptr<IcpModel> model;
  std::vector<std::vector<Eigen::Vector3f>> points, normals;
  double mean_points = 0;
};

SurfaceCloud CarveFromTruth(const Rig& rig, const sim::StudioRenderer& renderer, const sim::Performer& performer,
                            const sim::SimPose& pose, double voxel) {
  const std::vector<sim::RenderedView> views = renderer.RenderFrameset(performer, pose, 1);
  std::vector<cv::Mat> masks;
  for (const sim::RenderedView& v : views) masks.push_back(v.true_mask);
  CarveOptions o;
  o.voxel_size = voxel;
  o.mesh = false;
  return CarveFrameset(rig, masks, o).surface;
}

const Scene& GetScene() {
  static const Scene scene = [] {
    Scene s;
    RingRigOptions ro;
    ro.width = 640;
    ro.height = 480;
    const Rig rig = MakeRingRig(ro);
    const sim::Performer performer{sim::PerformerOptions{}};
    sim::StudioOptions so;
    so.noise_sigma = 0;
    const sim::StudioRenderer renderer(rig, so);
    const sim::SimPose scan = sim::MotionPose(sim::Motion::kScanPose, performer, 0);
    const SurfaceCloud scan_hull = CarveFromTruth(rig, renderer, performer, scan, 0.005);
    s.model = std::make_unique<IcpModel>(
        IcpModel::Prepare(bench::GroundTruthTemplate(performer, scan, scan_hull.points, scan_hull.normals, "in memory")));
    for (int f = 0; f < 180; f += 30) {
      const SurfaceCloud c =
          CarveFromTruth(rig, renderer, performer, sim::MotionPose(sim::Motion::kGestures, performer, f), 0.01);
      s.points.push_back(c.points);
      s.normals.push_back(c.normals);
      s.mean_points += double(c.points.size()) / 6;
    }
    return s;
  }();
  return scene;
}

void BM_FitFrame(benchmark::State& state) {
  const Scene& s = GetScene();
  FrameFitOptions o;
  o.refine.iterations = int(state.range(0));
  o.root_trunk_segments = int(state.range(1));
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  std::size_t i = 0;
  double inliers = 0, hypotheses = 0;
  for (auto _ : state) {
    const FrameFit f = FitFrame(*s.model, s.points[i % s.points.size()], s.normals[i % s.points.size()], o);
    inliers += f.inlier_ratio;
    hypotheses += f.hypotheses;
    ++i;
    benchmark::DoNotOptimize(f.pose.root_position);
  }
  state.counters["hull_points"] = s.mean_points;
  state.counters["inlier_ratio"] = inliers / std::max<std::size_t>(1, i);
  state.counters["hypotheses"] = hypotheses / std::max<std::size_t>(1, i);  // full hierarchies solved per frame
  state.SetLabel(std::string(o.refine.iterations ? "hierarchy + refinement" : "hierarchy only (paper)") +
                 (o.root_trunk_segments ? ", root starts also by the trunk" : ", root starts by the root alone"));
}
// Args: refinement iterations, root_trunk_segments.
BENCHMARK(BM_FitFrame)->Args({8, 2})->Args({0, 2})->Args({8, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FitFramesParallel(benchmark::State& state) {
  const Scene& s = GetScene();
  const FrameFitOptions o;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, int(state.range(0)));
  const int frames = 12;
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(0, frames, [&](int i) {
      const FrameFit f = FitFrame(*s.model, s.points[i % s.points.size()], s.normals[i % s.points.size()], o);
      benchmark::DoNotOptimize(f.pose.root_position);
    });
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["ms_per_frame"] = 1000 * seconds / (double(state.iterations()) * frames);
  state.SetItemsProcessed(state.iterations() * frames);
}
BENCHMARK(BM_FitFramesParallel)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PclBaseline(benchmark::State& state) {
  const Scene& s = GetScene();
  const KinematicModel& km = s.model->kinematics();
  std::vector<Eigen::Isometry3d> init(km.JointCount());
  for (int j = 0; j < km.JointCount(); ++j) init[j] = km.world_from_fixed_neutral(j);
  std::size_t i = 0;
  for (auto _ : state) {
    const PclBaselineResult r = FitSegmentsWithPcl(*s.model, s.points[i++ % s.points.size()], init, PclBaselineOptions{});
    benchmark::DoNotOptimize(r.world_from_joint[0]);
  }
}
BENCHMARK(BM_PclBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PrepareModel(benchmark::State& state) {
  const Scene& s = GetScene();
  BodyTemplate body;
  body.model = s.model->kinematics();
  for (int j = 0; j < s.model->SegmentCount(); ++j) {
    const SegmentSurface& seg = s.model->segment(j);
    const Eigen::Isometry3d w = body.model.world_from_fixed_neutral(j);
    for (std::size_t k = 0; k < seg.points.size(); ++k) {
      body.surface.positions.push_back((w * seg.points[k].cast<double>()).cast<float>());
      body.surface.normals.push_back((w.linear() * seg.normals[k].cast<double>()).normalized().cast<float>());
      body.surface.segment.push_back(j);
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(IcpModel::Prepare(body).SampleCount());
  state.counters["template_points"] = body.surface.size();
}
BENCHMARK(BM_PrepareModel)->Unit(benchmark::kMillisecond)->UseRealTime();

struct SessionFrames {
  std::vector<std::vector<Eigen::Vector3f>> points, normals;
};

void BM_FitSession(benchmark::State& state, const IcpModel* model, const SessionFrames* f, FrameFitOptions o) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
  const int frames = int(f->points.size());
  double seconds = 0;
  int poor = 0;
  for (auto _ : state) {
    std::vector<int> flagged(frames, 0);
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(0, frames, [&](int i) {
      const FrameFit fit = FitFrame(*model, f->points[i], f->normals[i], o);
      flagged[i] = fit.status != FitStatus::kOk;
    });
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    poor = 0;
    for (int x : flagged) poor += x;
  }
  state.counters["ms_per_frame"] = 1000 * seconds / (double(state.iterations()) * std::max(1, frames));
  state.counters["frames"] = frames;
  state.counters["poor_frames"] = poor;
}

// BM_TrackSession: the same frames tracked in order as the live studio and `hullcap track
// --from-previous` do, one fit at a time (each from the previous pose when that fit was ok), with a
// workspace kept; ms_per_frame is the wall time of one fit. Side by side: start_pose_first (the live
// studio's) and full_search (every root start ranked on every frame, the default).
void BM_TrackSession(benchmark::State& state, const IcpModel* model, const SessionFrames* f, FrameFitOptions o) {
  const int frames = int(f->points.size());
  double seconds = 0;
  int poor = 0, quick = 0;
  for (auto _ : state) {
    FitWorkspace workspace;
    BodyPose previous;
    bool have_previous = false;
    poor = quick = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; ++i) {
      const FrameFit fit = FitFrame(*model, f->points[i], f->normals[i], o, have_previous ? &previous : nullptr, &workspace);
      have_previous = fit.status == FitStatus::kOk;
      if (have_previous) previous = fit.pose;
      poor += fit.status != FitStatus::kOk;
      quick += fit.root_candidates == 1;
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  state.counters["ms_per_frame"] = 1000 * seconds / (double(state.iterations()) * std::max(1, frames));
  state.counters["frames"] = frames;
  state.counters["poor_frames"] = poor;
  state.counters["start_pose_only"] = quick;
}

// Sessions on disk from the environment (see the top of the file); nothing when unset.
void RegisterSessions() {
  const char* tpl = std::getenv("HULLCAP_BENCH_TEMPLATE");
  const char* list = std::getenv("HULLCAP_BENCH_SESSIONS");
  if (!tpl || !list) return;
  static const IcpModel model = IcpModel::Prepare(LoadTemplate(tpl));
  std::stringstream ss(list);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    auto* f = new SessionFrames;  // lives as long as the benchmarks
    const Session session = Session::Open(dir);
    for (int i = session.first_frame(); i < session.end_frame(); ++i) {
      std::vector<Eigen::Vector3f> p, n;
      std::string file, why;
      if (!LoadHullSurface((std::filesystem::path(dir) / "hulls").string(), i, &p, &n, &file, &why)) continue;
      f->points.push_back(std::move(p));
      f->normals.push_back(std::move(n));
    }
    // Side by side: the default recovery (a poor limb refitted) and the root searched again on
    // every poor frame (limb_recovery_starts = 0, the recovery before the limb's).
    FrameFitOptions root_search;
    root_search.limb_recovery_starts = 0;
    const std::string name = std::filesystem::path(dir).filename().string();
    for (const auto& [label, o] : {std::pair<std::string, FrameFitOptions>{"limb_recovery", FrameFitOptions{}},
                                   std::pair<std::string, FrameFitOptions>{"root_search", root_search}})
      benchmark::RegisterBenchmark(("BM_FitSession/" + name + "/" + label).c_str(), BM_FitSession, &model, f, o)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(1);
    FrameFitOptions first;
    first.start_pose_first = true;
    for (const auto& [label, o] : {std::pair<std::string, FrameFitOptions>{"start_pose_first", first},
                                   std::pair<std::string, FrameFitOptions>{"full_search", FrameFitOptions{}}})
      benchmark::RegisterBenchmark(("BM_TrackSession/" + name + "/" + label).c_str(), BM_TrackSession, &model, f, o)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RegisterSessions();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
