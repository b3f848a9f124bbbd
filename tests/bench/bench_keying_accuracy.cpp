// Keying accuracy on the simulated studio (16 cameras, 640x480 ring rig, noise, shadow, spill and
// lens blur on): per camera IoU, precision and recall against the true silhouettes, for several
// motions and for the dark-navy-trousers preset. Each camera gets 20 clean plates and the
// auto-tuned keyer, as `hullcap key` does.
//   bench_keying_accuracy [--frames N] [--motions gestures,walk_in_place,squat_lift] [--no-navy]
#include "capture/keying/auto_tune.h"
#include "capture/keying/key_frame.h"
#include "capture/keying/mask_metrics.h"
#include "rigs/ring_rig.h"
#include "sim/motion.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"

#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace hullcap;
using namespace hullcap::keying;

namespace {
struct Table {
  std::vector<MaskComparison> cam;
  std::vector<double> min_iou;
  int frames = 0;
};

std::vector<KeyerModel> BuildModels(const sim::StudioRenderer& renderer, const Rig& rig, const sim::Performer& performer,
                                    sim::Motion motion, int frames) {
  std::vector<KeyerModel> models(rig.CameraCount());
  tbb::parallel_for(0, rig.CameraCount(), [&](int c) {
    const Camera& cam = rig.cameras[c];
    std::vector<cv::Mat> plates;
    for (int k = 0; k < 20; ++k) plates.push_back(renderer.RenderCleanPlate(c, 5000 + k));
    std::vector<cv::Mat> sample;
    for (int i = 0; i < 3; ++i) {
      const int f = (2 * i + 1) * frames / 6;
      sample.push_back(renderer.Render(c, performer, sim::MotionPose(motion, performer, f), 9000 + f).image);
    }
    const AutoTuneResult tuned = AutoTune(cam.name, cam.width, cam.height, plates, sample, KeyerOptions());
    models[c] = KeyerModel::Build(cam.name, cam.width, cam.height,
                                  ComputeCleanPlateStats(cam.name, cam.width, cam.height, plates), tuned.options);
  });
  return models;
}

Table Evaluate(const Rig& rig, sim::Motion motion, sim::Clothing clothing, int frames, double* key_seconds) {
  sim::PerformerOptions po;
  po.clothing = clothing;
  const sim::Performer performer(po);
  const sim::StudioRenderer renderer(rig, sim::StudioOptions{});
  const int total = sim::DefaultFrameCount(motion);
  const std::vector<KeyerModel> models = BuildModels(renderer, rig, performer, motion, total);
  Table t;
  t.cam.resize(rig.CameraCount());
  t.min_iou.assign(rig.CameraCount(), 1.0);
  for (int i = 0; i < frames; ++i) {
    const int f = int((i + 0.5) * total / frames);
    const auto views = renderer.RenderFrameset(performer, sim::MotionPose(motion, performer, f), 100 + f);
    std::vector<cv::Mat> images;
    for (const auto& v : views) images.push_back(v.image);
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<KeyResult> keyed = KeyFrameset(models, images, f);
    *key_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (int c = 0; c < rig.CameraCount(); ++c) {
      const MaskComparison m = CompareMasks(keyed[c].mask, views[c].true_mask);
      t.cam[c] += m;
      t.min_iou[c] = std::min(t.min_iou[c], m.iou());
    }
    ++t.frames;
  }
  return t;
}

void Print(const char* title, const Rig& rig, const Table& t) {
  std::printf("\n%s (%d frames x %d cameras)\n", title, t.frames, rig.CameraCount());
  std::printf("%-8s %9s %9s %9s %9s\n", "camera", "IoU", "min IoU", "precision", "recall");
  MaskComparison all;
  double mean = 0, worst = 1;
  for (int c = 0; c < rig.CameraCount(); ++c) {
    std::printf("%-8s %9.4f %9.4f %9.4f %9.4f\n", rig.cameras[c].name.c_str(), t.cam[c].iou(), t.min_iou[c],
                t.cam[c].precision(), t.cam[c].recall());
    all += t.cam[c];
    mean += t.cam[c].iou();
    worst = std::min(worst, t.cam[c].iou());
  }
  std::printf("%-8s %9.4f %9s %9.4f %9.4f   mean camera IoU %.4f, worst camera %.4f\n", "all", all.iou(), "",
              all.precision(), all.recall(), mean / rig.CameraCount(), worst);
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 8;
  std::string motions = "gestures,walk_in_place,squat_lift";
  bool navy = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--motions") && i + 1 < argc) motions = argv[++i];
    else if (!std::strcmp(argv[i], "--no-navy")) navy = false;
    else {
      std::fprintf(stderr, "usage: %s [--frames N] [--motions a,b,c] [--no-navy]\n", argv[0]);
      return 2;
    }
  }
  RingRigOptions ro;
  ro.width = 640;
  ro.height = 480;
  const Rig rig = MakeRingRig(ro);
  std::vector<sim::Motion> list;
  std::stringstream ss(motions);
  for (std::string m; std::getline(ss, m, ',');) list.push_back(sim::ParseMotion(m));
  double key_seconds = 0;
  int keyed_framesets = 0;
  Table total;
  total.cam.resize(rig.CameraCount());
  total.min_iou.assign(rig.CameraCount(), 1.0);
  for (sim::Motion m : list) {
    const Table t = Evaluate(rig, m, sim::Clothing::kDefault, frames, &key_seconds);
    keyed_framesets += t.frames;
    Print((std::string("motion ") + sim::MotionName(m) + ", default clothing").c_str(), rig, t);
    for (int c = 0; c < rig.CameraCount(); ++c) {
      total.cam[c] += t.cam[c];
      total.min_iou[c] = std::min(total.min_iou[c], t.min_iou[c]);
    }
    total.frames += t.frames;
  }
  Print("all motions, default clothing", rig, total);
  if (navy) {
    const Table t = Evaluate(rig, list.front(), sim::Clothing::kNavyTrousers, frames, &key_seconds);
    keyed_framesets += t.frames;
    Print((std::string("motion ") + sim::MotionName(list.front()) + ", dark navy trousers").c_str(), rig, t);
  }
  std::printf("\nkeying alone: %.1f ms per 16-camera frameset (%d framesets)\n", 1000 * key_seconds / keyed_framesets,
              keyed_framesets);
  return 0;
}
