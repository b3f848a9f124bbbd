#include "sim/performer_corpus.h"

#include "common/input_error.h"
#include "sim/counter_rng.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hullcap::sim {

namespace {

constexpr int kTuneCount = 8;
constexpr int kHeldOutCount = 12;

// Draws from one stream per part: the parts share no body.
class Draws {
 public:
  explicit Draws(std::uint64_t key) : key_(key) {}
  double Uniform(double lo, double hi) {
    const double u = (double(Hash64(key_, counter_++) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
    return lo + (hi - lo) * u;
  }
  // Normal, clipped at +-2.2 sigma so no body leaves the range real adults span.
  double Normal(double mean, double sd) {
    const double u1 = Uniform(0, 1), u2 = Uniform(0, 1);
    const double n = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    return mean + sd * std::clamp(n, -2.2, 2.2);
  }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

// Segment proportions relative to stature, as multipliers of the mean body (the simulator's Winter
// ratios). Spreads from the ANSUR II (2012) summary statistics divided by the stature-explained
// part (lengths over stature vary 3.5-5 %, breadths 5-8 %, depths ~8 %); the female population's
// shifts from the same survey's sex differences relative to stature (wider hips, narrower
// shoulders, a relatively shorter forearm).
struct Spread {
  double male_mean, female_mean, sd;
};
constexpr Spread kUpperArm{1.00, 0.99, 0.040}, kForearm{1.01, 0.975, 0.045}, kHand{1.00, 0.98, 0.040},
    kThigh{1.00, 1.01, 0.035}, kShank{1.00, 0.99, 0.040}, kFoot{1.00, 0.97, 0.040}, kTrunk{1.00, 1.00, 0.030},
    kNeck{1.00, 0.97, 0.060}, kHead{1.00, 1.01, 0.040}, kShoulderWidth{1.02, 0.94, 0.050},
    kHipWidth{0.98, 1.07, 0.070}, kTrunkDepth{1.00, 0.98, 0.080}, kLimbGirth{1.00, 0.97, 0.060},
    kTorsoGirth{1.00, 0.98, 0.050};

double Multiplier(Draws& d, const Spread& s, bool female) {
  return std::clamp(d.Normal(female ? s.female_mean : s.male_mean, s.sd), 0.80, 1.20);
}

CorpusPerformer Draw(CorpusSplit split, int index) {
  Draws d(HashCombine(split == CorpusSplit::kTune ? 0x7017e5eedULL : 0x4e1d0017ULL, std::uint64_t(index)));
  CorpusPerformer c;
  c.split = split;
  char name[32];
  std::snprintf(name, sizeof name, "%s-%02d", CorpusSplitName(split), index + 1);
  c.name = name;
  c.female = index % 2 == 1;
  PerformerOptions& p = c.performer;
  // Stature (ANSUR II: men 175.6 +- 6.9 cm, women 162.8 +- 6.4 cm); each part also holds the range's
  // ends, which a studio meets too.
  const int n = split == CorpusSplit::kTune ? kTuneCount : kHeldOutCount;
  if (index == 0)
    p.height = 1.52;
  else if (index == n - 1)
    p.height = 1.98;
  else
    p.height = std::clamp(c.female ? d.Normal(1.628, 0.064) : d.Normal(1.756, 0.069), 1.50, 2.00);
  p.build = d.Uniform(0.0, 1.0);
  p.seed = std::uint32_t(1000 + 100 * int(split) + index);
  p.clothing = index % 3 == 2 ? Clothing::kNavyTrousers : Clothing::kDefault;
  BodyProportions& r = p.proportions;
  r.upper_arm = Multiplier(d, kUpperArm, c.female);
  r.forearm = Multiplier(d, kForearm, c.female);
  r.hand = Multiplier(d, kHand, c.female);
  r.thigh = Multiplier(d, kThigh, c.female);
  r.shank = Multiplier(d, kShank, c.female);
  r.foot = Multiplier(d, kFoot, c.female);
  r.trunk = Multiplier(d, kTrunk, c.female);
  r.neck = Multiplier(d, kNeck, c.female);
  r.head = Multiplier(d, kHead, c.female);
  r.shoulder_width = Multiplier(d, kShoulderWidth, c.female);
  r.hip_width = Multiplier(d, kHipWidth, c.female);
  r.trunk_depth = Multiplier(d, kTrunkDepth, c.female);
  r.limb_girth = Multiplier(d, kLimbGirth, c.female);
  r.torso_girth = Multiplier(d, kTorsoGirth, c.female);
  // The scan pose as people hold it when asked for an A-pose.
  ScanPoseOptions& s = c.scan_pose;
  s.arm_abduction_deg = d.Uniform(25, 70);
  s.arm_flexion_deg = d.Uniform(-5, 20);
  s.elbow_flexion_deg = d.Uniform(0, 90);
  s.arm_rotation_deg = d.Uniform(-40, 40);  // the elbow's bend from forward towards out or in
  s.hip_abduction_deg = d.Uniform(3, 12);
  s.knee_flexion_deg = d.Uniform(0, 10);
  s.lean_deg = d.Uniform(-4, 4);
  s.side_lean_deg = d.Uniform(-3, 3);
  s.turn_deg = d.Uniform(-20, 20);
  s.asymmetry = d.Uniform(-0.15, 0.15);
  // One performer of each part holds the elbows bent forward at 90 degrees, the case a frontal
  // silhouette cannot see.
  if (index == 2) {
    s.elbow_flexion_deg = 90;
    s.arm_rotation_deg = 0;
    s.asymmetry = 0;
  }
  return c;
}

}  // namespace

const char* CorpusSplitName(CorpusSplit s) { return s == CorpusSplit::kTune ? "tune" : "heldout"; }

CorpusSplit ParseCorpusSplit(const std::string& name) {
  if (name == "tune") return CorpusSplit::kTune;
  if (name == "heldout") return CorpusSplit::kHeldOut;
  throw InputError("unknown corpus part '" + name + "' (use tune or heldout)");
}

std::string CorpusPerformer::Describe() const {
  const BodyProportions& r = performer.proportions;
  const ScanPoseOptions& s = scan_pose;
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s: %s, %.2f m, build %.2f, %s; upper arm x%.2f, forearm x%.2f, thigh x%.2f, shank x%.2f, "
                "shoulders x%.2f, hips x%.2f, depth x%.2f; arms %.0f deg out, elbows %.0f deg (turned %+.0f), "
                "knees %.0f deg, legs %.0f deg out, lean %+.0f, turn %+.0f",
                name.c_str(), female ? "female" : "male", performer.height, performer.build,
                ClothingName(performer.clothing), r.upper_arm, r.forearm, r.thigh, r.shank, r.shoulder_width,
                r.hip_width, r.trunk_depth, s.arm_abduction_deg, s.elbow_flexion_deg, s.arm_rotation_deg,
                s.knee_flexion_deg, s.hip_abduction_deg, s.lean_deg, s.turn_deg);
  return buf;
}

std::vector<CorpusPerformer> ValidationCorpus(CorpusSplit split) {
  std::vector<CorpusPerformer> out;
  const int n = split == CorpusSplit::kTune ? kTuneCount : kHeldOutCount;
  for (int i = 0; i < n; ++i) out.push_back(Draw(split, i));
  return out;
}

CorpusPerformer FindCorpusPerformer(const std::string& name) {
  for (CorpusSplit split : {CorpusSplit::kTune, CorpusSplit::kHeldOut})
    for (const CorpusPerformer& c : ValidationCorpus(split))
      if (c.name == name) return c;
  char known[96];
  std::snprintf(known, sizeof known, "tune-01 .. tune-%02d or heldout-01 .. heldout-%02d", kTuneCount, kHeldOutCount);
  throw InputError("unknown corpus performer '" + name + "' (use " + known + ")");
}

}  // namespace hullcap::sim
