// Keying accuracy on the simulated studio (16 cameras, 640x480 ring rig, noise, shadows, spill and
// lens blur on): per camera IoU, precision and recall against the true silhouettes. Each camera
// gets 20 clean plates and the auto-tuned keyer, as `hullcap key` does.
//
//   bench_keying_accuracy [--frames N] [--motions a,b,c] [--no-navy]
//       the tuning split: the default body in the given motions (gestures, walk_in_place,
//       squat_lift) and the dark-navy preset in the first of them;
//   bench_keying_accuracy --held-out [--frames N]
//       the held-out split: other bodies (height, build, proportion seed), other motions and other
//       noise seeds, never used to choose the keyer's rules or settings (docs/keying.md).
//   Common: [--studios soft,hard,hard_uneven] (default soft) runs each studio in turn and ends
//   with a summary line per studio; [--baseline] keys with the soft-shadow rules only (shadows
//   down to 0.30 everywhere, no spill test), for before/after figures; [--keyer JSON]
//   starts from these keyer options (a partial KeyerOptions JSON object) instead of the defaults.
#include "capture/keying/auto_tune.h"
#include "capture/keying/key_frame.h"
#include "capture/keying/mask_metrics.h"
#include "rigs/ring_rig.h"
#include "sim/motion.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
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
  explicit Table(int cameras = 0) : cam(cameras), min_iou(cameras, 1.0) {}
  void Add(const Table& t) {
    for (std::size_t c = 0; c < cam.size(); ++c) cam[c] += t.cam[c], min_iou[c] = std::min(min_iou[c], t.min_iou[c]);
    frames += t.frames;
  }
  double MeanIou() const {
    double s = 0;
    for (const auto& c : cam) s += c.iou();
    return s / double(cam.size());
  }
  int Worst() const {
    int w = 0;
    for (int c = 1; c < int(cam.size()); ++c)
      if (cam[c].iou() < cam[w].iou()) w = c;
    return w;
  }
};

// One body in one motion; seeds keep the splits' noise apart.
struct Case {
  std::string name;
  sim::PerformerOptions body;
  sim::Motion motion;
  std::uint64_t seed_base;   // noise: plates seed_base + k, auto-tuning frames seed_base + 4000 + f
  std::uint64_t frame_seed;  // noise of keyed frame f: frame_seed + f
};

sim::PerformerOptions Body(double height, double build, std::uint32_t seed, sim::Clothing clothing) {
  sim::PerformerOptions po;
  po.height = height;
  po.build = build;
  po.seed = seed;
  po.clothing = clothing;
  return po;
}

// The held-out split: bodies, motions and seeds that no keyer rule or setting was chosen on.
std::vector<Case> HeldOutCases() {
  return {{"1.62 m slim (seed 7), turn", Body(1.62, 0.15, 7, sim::Clothing::kDefault), sim::Motion::kTurn, 21000, 29000},
          {"1.90 m heavy (seed 3), walk_path", Body(1.90, 0.85, 3, sim::Clothing::kDefault), sim::Motion::kWalkPath,
           31000, 39000},
          {"1.70 m navy trousers (seed 11), arm_against_torso", Body(1.70, 0.55, 11, sim::Clothing::kNavyTrousers),
           sim::Motion::kArmAgainstTorso, 41000, 49000}};
}

std::vector<KeyerModel> BuildModels(const sim::StudioRenderer& renderer, const Rig& rig, const sim::Performer& performer,
                                    const Case& k, int frames, const KeyerOptions& base) {
  std::vector<KeyerModel> models(rig.CameraCount());
  tbb::parallel_for(0, rig.CameraCount(), [&](int c) {
    const Camera& cam = rig.cameras[c];
    std::vector<cv::Mat> plates;
    for (int i = 0; i < 20; ++i) plates.push_back(renderer.RenderCleanPlate(c, k.seed_base + i));
    std::vector<cv::Mat> sample;
    for (int i = 0; i < 3; ++i) {
      const int f = (2 * i + 1) * frames / 6;
      sample.push_back(renderer.Render(c, performer, sim::MotionPose(k.motion, performer, f), k.seed_base + 4000 + f).image);
    }
    const AutoTuneResult tuned = AutoTune(cam.name, cam.width, cam.height, plates, sample, base);
    models[c] = KeyerModel::Build(cam.name, cam.width, cam.height,
                                  ComputeCleanPlateStats(cam.name, cam.width, cam.height, plates), tuned.options,
                                  HardShadowRegion(cam, rig.capture_volume, tuned.options.shadow.floor_reach));
  });
  return models;
}

Table Evaluate(const Rig& rig, const sim::StudioOptions& studio, const Case& k, int frames, const KeyerOptions& base,
               double* key_seconds) {
  const sim::Performer performer(k.body);
  const sim::StudioRenderer renderer(rig, studio);
  const int total = sim::DefaultFrameCount(k.motion);
  const std::vector<KeyerModel> models = BuildModels(renderer, rig, performer, k, total, base);
  Table t(rig.CameraCount());
  for (int i = 0; i < frames; ++i) {
    const int f = int((i + 0.5) * total / frames);
    const auto views = renderer.RenderFrameset(performer, sim::MotionPose(k.motion, performer, f), k.frame_seed + f);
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

void Print(const std::string& title, const Rig& rig, const Table& t) {
  std::printf("\n%s (%d frames x %d cameras)\n", title.c_str(), t.frames, rig.CameraCount());
  std::printf("%-8s %9s %9s %9s %9s\n", "camera", "IoU", "min IoU", "precision", "recall");
  MaskComparison all;
  for (int c = 0; c < rig.CameraCount(); ++c) {
    std::printf("%-8s %9.4f %9.4f %9.4f %9.4f\n", rig.cameras[c].name.c_str(), t.cam[c].iou(), t.min_iou[c],
                t.cam[c].precision(), t.cam[c].recall());
    all += t.cam[c];
  }
  std::printf("%-8s %9.4f %9s %9.4f %9.4f   mean camera IoU %.4f, worst camera %.4f\n", "all", all.iou(), "",
              all.precision(), all.recall(), t.MeanIou(), t.cam[t.Worst()].iou());
}

sim::StudioOptions Studio(const std::string& name) {
  sim::StudioOptions s;
  if (name == "soft") return s;
  s.shadows = sim::ShadowStyle::kHard;
  if (name == "hard") return s;
  if (name == "hard_uneven") {
    s.light_gradient = 2.0;
    return s;
  }
  std::fprintf(stderr, "unknown studio '%s' (soft, hard or hard_uneven)\n", name.c_str());
  std::exit(2);
}

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  for (std::string m; std::getline(ss, m, ',');) out.push_back(m);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  int frames = 8;
  std::string motions = "gestures,walk_in_place,squat_lift", studios = "soft";
  bool navy = true, held_out = false, baseline = false;
  std::string keyer_json;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--motions") && i + 1 < argc) motions = argv[++i];
    else if (!std::strcmp(argv[i], "--studios") && i + 1 < argc) studios = argv[++i];
    else if (!std::strcmp(argv[i], "--no-navy")) navy = false;
    else if (!std::strcmp(argv[i], "--held-out")) held_out = true;
    else if (!std::strcmp(argv[i], "--baseline")) baseline = true;
    else if (!std::strcmp(argv[i], "--keyer") && i + 1 < argc) keyer_json = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: %s [--frames N] [--motions a,b,c] [--no-navy] [--held-out] [--studios soft,hard,hard_uneven] "
                   "[--baseline] [--keyer JSON]\n",
                   argv[0]);
      return 2;
    }
  }
  RingRigOptions ro;
  ro.width = 640;
  ro.height = 480;
  const Rig rig = MakeRingRig(ro);
  KeyerOptions base = keyer_json.empty() ? KeyerOptions() : KeyerOptions::FromJson(keyer_json, "--keyer");
  if (baseline) {
    base.shadow.hard_alpha_min = 0.30;
    base.shadow.spill_radius = 0;
  }
  std::vector<Case> cases;
  if (held_out) {
    cases = HeldOutCases();
  } else {
    for (const std::string& m : Split(motions))
      cases.push_back({std::string("motion ") + m + ", default clothing", sim::PerformerOptions{}, sim::ParseMotion(m), 5000, 100});
  }
  const bool navy_case = navy && !held_out && !cases.empty();
  struct Summary {
    std::string studio;
    Table all;
    double min_frame = 1;
  };
  std::vector<Summary> summaries;
  double key_seconds = 0;
  int keyed_framesets = 0;
  for (const std::string& name : Split(studios)) {
    const sim::StudioOptions studio = Studio(name);
    const std::string tag = ", " + name + " shadows" + (name == "hard_uneven" ? " and light gradient 2" : "");
    Summary s{name, Table(rig.CameraCount())};
    Table motions_total(rig.CameraCount());
    for (const Case& k : cases) {
      const Table t = Evaluate(rig, studio, k, frames, base, &key_seconds);
      keyed_framesets += t.frames;
      Print(k.name + tag, rig, t);
      motions_total.Add(t);
    }
    Print(std::string(held_out ? "all held-out cases" : "all motions, default clothing") + tag, rig, motions_total);
    s.all.Add(motions_total);
    if (navy_case) {
      Case k = cases.front();
      k.body.clothing = sim::Clothing::kNavyTrousers;
      k.name += " -> dark navy trousers";
      const Table t = Evaluate(rig, studio, k, frames, base, &key_seconds);
      keyed_framesets += t.frames;
      Print(std::string("motion ") + sim::MotionName(k.motion) + ", dark navy trousers" + tag, rig, t);
      s.all.Add(t);
    }
    for (double v : s.all.min_iou) s.min_frame = std::min(s.min_frame, v);
    summaries.push_back(s);
  }
  std::printf("\nsummary (%s split%s; every case above pooled)\n", held_out ? "held-out" : "tuning",
              baseline ? ", soft-shadow rules only" : "");
  std::printf("%-12s %9s %12s %18s %14s\n", "studio", "IoU", "mean camera", "worst camera", "worst frame");
  for (const Summary& s : summaries) {
    MaskComparison pooled;
    for (const auto& c : s.all.cam) pooled += c;
    const int w = s.all.Worst();
    std::printf("%-12s %9.4f %12.4f %9.4f (%s) %14.4f\n", s.studio.c_str(), pooled.iou(), s.all.MeanIou(),
                s.all.cam[w].iou(), rig.cameras[w].name.c_str(), s.min_frame);
  }
  std::printf("\nkeying alone: %.1f ms per 16-camera frameset (%d framesets)\n", 1000 * key_seconds / keyed_framesets,
              keyed_framesets);
  return 0;
}
