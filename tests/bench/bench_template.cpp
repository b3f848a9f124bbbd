// The template builder on simulated scans: accuracy per body and joint against the simulator's
// ground truth, on hulls carved (carve/carve_frameset.h, 5 mm) from the simulator's true
// silhouettes of a 16-camera ring, and on the true occupancy (sim::TrueOccupancy) for comparison;
// both with the carver's surface points (ExtractSurface). Plus the speed of the build.
//
//   bench_template --accuracy                       7 bodies, 1280x1024 cameras, 5 mm voxels
//   bench_template --accuracy --width 640 --voxel 0.005
//   bench_template --corpus heldout                 the validation corpus (sim/performer_corpus.h):
//                                                   bodies, scan poses and a rig the builder was not
//                                                   tuned on; --performer NAME: one, with its arm axes;
//                                                   --rom 30: each template refined by a 30-frame
//                                                   range-of-motion trial (icp/functional)
//   bench_template                                  build speed (Google Benchmark flags apply)
#include "carve/carve_frameset.h"
#include "carve/hull_surface.h"
#include "icp/functional/functional_joints.h"
#include "rigs/ring_rig.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim/performer.h"
#include "sim/performer_corpus.h"
#include "sim/studio_renderer.h"
#include "skeleton/humanoid.h"
#include "skeleton/scan/template_builder.h"
#include "tests/skeleton/scan_truth.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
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

// The corpus is filmed by a rig the project's own tests do not use: 16 cameras at 1024x768 on a
// 4 m ring at two other heights, round a larger 2.6 x 2.6 m volume in which a tall performer's
// outstretched arms fit.
Rig CorpusRig() {
  RingRigOptions o;
  o.name = "corpus16_1024x768";
  o.width = 1024;
  o.height = 768;
  o.radius = 4.0;
  o.ring_heights = {0.5, 2.4};
  o.look_at_height = 1.1;
  o.capture_volume.min = Eigen::Vector3d(-1.3, -1.3, 0.0);
  o.capture_volume.max = Eigen::Vector3d(1.3, 1.3, 2.3);
  o.k1 = -0.12;
  o.k2 = 0.05;
  return MakeRingRig(o);
}

BenchScan MakeScan(const sim::Performer& performer, const Rig& rig, double voxel,
                   const sim::ScanPoseOptions& scan_pose = {}) {
  BenchScan s;
  const sim::SimPose pose = sim::ScanPoseWith(performer, scan_pose);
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

// The corpus: per body the status and every joint's and limb bone's error; then per joint and bone
// over the bodies, and the summary the targets are stated in.
// A range-of-motion trial of the performer (`frames` frames spread over the motion), each frame
// carved at 1 cm from the true silhouettes, refining the template's joint centres.
FunctionalJointResult RunTrial(const sim::Performer& performer, const Rig& rig, const BodyTemplate& seed, int frames) {
  sim::StudioOptions studio;
  studio.noise_sigma = 0;
  const sim::StudioRenderer renderer(rig, studio);
  std::vector<TrialFrame> trial;
  const int n = sim::DefaultFrameCount(sim::Motion::kRangeOfMotion);
  for (int k = 0; k < frames; ++k) {
    const int f = k * n / frames;
    const sim::SimPose pose = sim::MotionPose(sim::Motion::kRangeOfMotion, performer, f);
    std::vector<cv::Mat> masks;
    for (const sim::RenderedView& v : renderer.RenderFrameset(performer, pose, 1)) masks.push_back(v.true_mask);
    CarveOptions co;
    co.voxel_size = 0.01;
    co.mesh = false;
    CarveResult r = CarveFrameset(rig, masks, co);
    if (r.status != CarveStatus::kOk) continue;
    trial.push_back({f, std::move(r.surface.points), std::move(r.surface.normals)});
  }
  return RefineJointCentres(seed, trial);
}

int RunCorpus(const std::string& split_name, double voxel, const std::string& only, int trial_frames) {
  const sim::CorpusSplit split = sim::ParseCorpusSplit(split_name);
  const Rig rig = CorpusRig();
  const std::vector<sim::CorpusPerformer> corpus = sim::ValidationCorpus(split);
  std::printf("template builder on the '%s' corpus: %zu performers, %d cameras %dx%d, %.1f mm voxels, hulls carved "
              "from the true silhouettes; errors in cm\n",
              split_name.c_str(), corpus.size(), rig.CameraCount(), rig.cameras[0].width, rig.cameras[0].height,
              voxel * 1000);
  const int limb[] = {int(HumanoidJoint::kLeftArm),    int(HumanoidJoint::kLeftForeArm), int(HumanoidJoint::kRightArm),
                      int(HumanoidJoint::kRightForeArm), int(HumanoidJoint::kLeftUpLeg), int(HumanoidJoint::kLeftLeg),
                      int(HumanoidJoint::kRightUpLeg), int(HumanoidJoint::kRightLeg)};
  std::array<std::vector<double>, kHumanoidJointCount> joint_err, bone_err;
  std::vector<double> body_joint_mean, body_limb_mean;
  int usable = 0, refused = 0;
  for (const sim::CorpusPerformer& c : corpus) {
    if (!only.empty() && c.name != only) continue;
    const sim::Performer performer(c.performer);
    const BenchScan s = MakeScan(performer, rig, voxel, c.scan_pose);
    const TemplateBuildResult r = BuildTemplateFromScan(s.carved, s.carved_surface.points, s.carved_surface.normals);
    std::printf("\n%s\n", c.Describe().c_str());
    if (!only.empty())
      for (int side = 0; side < 2; ++side) {
        const ArmAxis& ax = r.joints.arm_axis[side];
        std::printf("  %s arm axis: %zu bands, length %.3f m, %d voxels, bend %.1f deg (weight %.2f, gap %.3f m), tip "
                    "(%.3f %.3f %.3f)\n",
                    side ? "right" : "left", ax.axis.centre.size(), ax.axis.length, ax.axis.voxel_count, ax.bend.angle_deg,
                    ax.bent_weight, ax.bend.gap, ax.axis.tip.x(), ax.axis.tip.y(), ax.axis.tip.z());
        for (std::size_t i = 0; i < ax.axis.centre.size(); ++i)
          std::printf("    %.3f: (%.3f %.3f %.3f) %d\n", ax.axis.distance[i], ax.axis.centre[i].x(), ax.axis.centre[i].y(),
                      ax.axis.centre[i].z(), ax.axis.voxels[i]);
      }
    for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
    if (!r.ok()) {
      ++refused;
      std::printf("  not usable: %s\n", r.reason.c_str());
      continue;
    }
    ++usable;
    testing::TemplateAccuracy a = testing::CompareWithTruth(r.body_template, performer, s.truth);
    if (trial_frames > 0) {
      const FunctionalJointResult f = RunTrial(performer, rig, r.body_template, trial_frames);
      BodyTemplate refined = r.body_template;
      refined.model = f.body_template.model;
      const testing::TemplateAccuracy b = testing::CompareWithTruth(refined, performer, s.truth);
      double limb_a = 0, limb_b = 0;
      for (int j : limb) limb_a += a.bone_error[j] / 8, limb_b += b.bone_error[j] / 8;
      std::printf("  range of motion: %d of %d frames fitted, %.1f s; joints mean %.2f -> %.2f, worst %.2f -> %.2f; "
                  "limb bones %.2f -> %.2f\n",
                  f.frames_fitted, f.frames_total, f.seconds, 100 * a.joint_mean, 100 * b.joint_mean, 100 * a.joint_max,
                  100 * b.joint_max, 100 * limb_a, 100 * limb_b);
      std::printf("  %-13s", "moved");
      for (int j = 0; j < kHumanoidJointCount; ++j) {
        double moved = 0;
        for (const FunctionalJoint& fj : f.joints)
          if (fj.joint == j) moved = fj.distance;
        std::printf(" %6.2f", 100 * moved);
      }
      std::printf("\n  %-13s", "centre before");
      for (int j = 0; j < kHumanoidJointCount; ++j) std::printf(" %6.2f", 100 * a.joint_error[j]);
      std::printf("\n");
      a = b;  // the tables below are of the refined template
    }
    double limb_mean = 0;
    for (int j : limb) limb_mean += a.bone_error[j] / 8;
    {
      const Eigen::Vector3d th = s.truth.truth.joint_position[int(sim::SimSegment::kLeftUpLeg)];
      const double floor_z = r.body.bbox_min.z();
      std::printf("  crotch %.3f m, hips: true %.3f, built %.3f m above the floor; pelvis half width %.3f m\n",
                  r.features.HeightOfRow(r.features.crotch.y(), r.view.pixel), th.z() - floor_z,
                  r.body_template.model.joint(int(HumanoidJoint::kLeftUpLeg)).origin.z() - floor_z,
                  r.joints.pelvis_half_width);
      auto canon = [&](sim::SimSegment seg) { return r.volume.FromWorld(s.truth.truth.joint_position[int(seg)]); };
      const Eigen::Vector3d tl = canon(sim::SimSegment::kLeftUpLeg), tr = canon(sim::SimSegment::kRightUpLeg);
      const Eigen::Vector3d bl = r.joints.joint[int(HumanoidJoint::kLeftUpLeg)], br = r.joints.joint[int(HumanoidJoint::kRightUpLeg)];
      const Eigen::Vector3d ta = canon(sim::SimSegment::kLeftArm), tb = canon(sim::SimSegment::kRightArm);
      const Eigen::Vector3d ba = r.joints.joint[int(HumanoidJoint::kLeftArm)], bb = r.joints.joint[int(HumanoidJoint::kRightArm)];
      std::printf("  hip separation: true %.3f, built %.3f m; hip error (l d z) left %+.3f %+.3f %+.3f right %+.3f %+.3f %+.3f\n",
                  (tl - tr).norm(), (bl - br).norm(), bl.x() - tl.x(), bl.y() - tl.y(), bl.z() - tl.z(), br.x() - tr.x(),
                  br.y() - tr.y(), br.z() - tr.z());
      std::printf("  shoulder error (l d z) left %+.3f %+.3f %+.3f right %+.3f %+.3f %+.3f\n", ba.x() - ta.x(),
                  ba.y() - ta.y(), ba.z() - ta.z(), bb.x() - tb.x(), bb.y() - tb.y(), bb.z() - tb.z());
    }
    std::printf("  joints mean %.2f, worst %.2f (%s); limb bones mean %.2f; segments right %.1f %%\n",
                100 * a.joint_mean, 100 * a.joint_max, HumanoidJointName(HumanoidJoint(a.worst_joint)),
                100 * limb_mean, 100 * a.segment_correct);
    std::printf("  %-13s", "joint");
    for (int j = 0; j < kHumanoidJointCount; ++j) std::printf(" %6.6s", HumanoidJointName(HumanoidJoint(j)));
    std::printf("\n  %-13s", "centre");
    for (int j = 0; j < kHumanoidJointCount; ++j) std::printf(" %6.2f", 100 * a.joint_error[j]);
    std::printf("\n  %-13s", "bone");
    for (int j = 0; j < kHumanoidJointCount; ++j) std::printf(" %6.2f", 100 * a.bone_error[j]);
    std::printf("\n");
    for (int j = 0; j < kHumanoidJointCount; ++j) joint_err[j].push_back(a.joint_error[j]), bone_err[j].push_back(a.bone_error[j]);
    body_joint_mean.push_back(a.joint_mean);
    body_limb_mean.push_back(limb_mean);
  }
  auto mean = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m += x;
    return v.empty() ? 0.0 : m / double(v.size());
  };
  auto max = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
  std::printf("\nover the %d usable performers (%d not usable)\n  %-14s | %11s %11s | %11s %11s\n", usable, refused,
              "joint", "centre mean", "centre max", "bone mean", "bone max");
  for (int j = 0; j < kHumanoidJointCount; ++j)
    std::printf("  %-14s | %11.2f %11.2f | %11.2f %11.2f\n", HumanoidJointName(HumanoidJoint(j)), 100 * mean(joint_err[j]),
                100 * max(joint_err[j]), 100 * mean(bone_err[j]), 100 * max(bone_err[j]));
  std::vector<double> all_joint, all_limb;
  for (int j = 0; j < kHumanoidJointCount; ++j) all_joint.insert(all_joint.end(), joint_err[j].begin(), joint_err[j].end());
  for (int j : limb) all_limb.insert(all_limb.end(), bone_err[j].begin(), bone_err[j].end());
  std::printf("summary: joint centres mean %.2f cm, worst %.2f cm; limb bone lengths mean %.2f cm, worst %.2f cm; "
              "%d of %zu usable\n",
              100 * mean(all_joint), 100 * max(all_joint), 100 * mean(all_limb), 100 * max(all_limb), usable,
              corpus.size());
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
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--corpus") == 0) {
      double voxel = 0.005;
      std::string only;  // --performer NAME: that one, with its arm axes printed
      int trial = 0;     // --rom N: refine each template with an N-frame range-of-motion trial
      for (int k = 1; k + 1 < argc; ++k) {
        if (std::strcmp(argv[k], "--voxel") == 0) voxel = std::atof(argv[k + 1]);
        if (std::strcmp(argv[k], "--performer") == 0) only = argv[k + 1];
        if (std::strcmp(argv[k], "--rom") == 0) trial = std::atoi(argv[k + 1]);
      }
      try {
        return hullcap::RunCorpus(argv[i + 1], voxel, only, trial);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_template: %s\n", e.what());
        return 2;
      }
    }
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
