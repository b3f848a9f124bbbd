#include "sim/body_model.h"

#include "sim/counter_rng.h"

#include <algorithm>
#include <cmath>

namespace hullcap::sim {

double RoundConeDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r1,
                         double r2) {
  // Inigo Quilez's exact round-cone distance (one square root per sample).
  const Eigen::Vector3d ba = b - a;
  const double l2 = ba.squaredNorm();
  if (l2 < 1e-18) return (p - a).norm() - std::max(r1, r2);
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const Eigen::Vector3d pa = p - a;
  const double y = pa.dot(ba);
  const double z = y - l2;
  const double x2 = (pa * l2 - ba * y).squaredNorm();
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : (rr < 0 ? -1.0 : 0.0)) * rr * rr * x2;
  const double sz = z > 0 ? 1.0 : (z < 0 ? -1.0 : 0.0);
  const double sy = y > 0 ? 1.0 : (y < 0 ? -1.0 : 0.0);
  if (sz * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if (sy * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

double SmoothMin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

double BodyPiece::Distance(const Eigen::Vector3d& p) const {
  if (squash == 1.0) return RoundConeDistance(p, a, b, ra, rb);
  // Stretch space along the squash axis about `a`, measure there, scale back (conservative).
  const double f = 1.0 / squash - 1.0;
  auto stretch = [&](const Eigen::Vector3d& q) {
    const Eigen::Vector3d d = q - a;
    return Eigen::Vector3d(a + d + f * d.dot(squash_axis) * squash_axis);
  };
  return RoundConeDistance(stretch(p), a, stretch(b), ra, rb) * std::min(1.0, squash);
}

namespace {

using V = Eigen::Vector3d;
constexpr int S(SimSegment s) { return int(s); }

// Deterministic normal variates from the seed (own generator: identical on every platform).
class Variation {
 public:
  explicit Variation(std::uint32_t seed) : key_(HashCombine(0x5eedb0d7ULL, seed)) {}
  // 1 + sigma * N(0, 1), clipped to +-2 sigma.
  double Factor(double sigma) {
    const double u1 = (double(Hash64(key_, counter_++) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
    const double u2 = (double(Hash64(key_, counter_++) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
    const double n = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    return 1.0 + sigma * std::clamp(n, -2.0, 2.0);
  }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

}  // namespace

BodyModel MakeBodyModel(const PerformerOptions& o) {
  BodyModel m;
  Variation var(o.seed);
  // Length factors, shared left/right (a symmetric body).
  // The seeded draws come first and always in this order, so a seed gives the same body whatever
  // the explicit proportions; those multiply the draws.
  const BodyProportions& pr = o.proportions;
  const double f_thigh = var.Factor(0.025) * pr.thigh, f_shank = var.Factor(0.025) * pr.shank,
               f_trunk = var.Factor(0.02) * pr.trunk, f_neck = var.Factor(0.03) * pr.neck,
               f_head = var.Factor(0.02) * pr.head, f_uparm = var.Factor(0.025) * pr.upper_arm,
               f_forearm = var.Factor(0.025) * pr.forearm, f_hand = var.Factor(0.03) * pr.hand,
               f_foot = var.Factor(0.03) * pr.foot, f_hipw = var.Factor(0.03) * pr.hip_width,
               f_shoulderw = var.Factor(0.03) * pr.shoulder_width;
  // Girths: build 0 (slim) .. 1 (heavy); build 0.4 is the average of the ratios below.
  const double g_torso = (0.86 + 0.36 * o.build) * var.Factor(0.03) * pr.torso_girth;
  const double g_limb = (0.90 + 0.25 * o.build) * var.Factor(0.03) * pr.limb_girth;
  const double depth = pr.trunk_depth;  // scales the torso's front-to-back flattening
  const double belly = 0.15 * (o.build - 0.4);

  // Segment ratios of standing height H (Winter 2009, Fig. 4.1): ankle 0.039, knee 0.285, hip
  // 0.530, shoulder 0.818, chin 0.870, head top 1.0; upper arm 0.186, forearm 0.146, hand 0.108,
  // foot length 0.152, hip joint separation ~0.096, shoulder joint separation ~0.21.
  const double thigh = 0.245 * f_thigh, shank = 0.246 * f_shank, ankle = 0.039 * f_shank;
  std::array<V, kSimSegmentCount>& off = m.offset;
  off[S(SimSegment::kHips)] = V(0, 0, ankle + shank + thigh);
  off[S(SimSegment::kSpine)] = V(0, 0.010, 0.050 * f_trunk);
  off[S(SimSegment::kChest)] = V(0, -0.005, 0.090 * f_trunk);
  off[S(SimSegment::kNeck)] = V(0, 0.005, 0.155 * f_trunk);
  off[S(SimSegment::kHead)] = V(0, -0.005, 0.065 * f_neck);
  m.head_centre = V(0, -0.015, 0.045 * f_head);
  m.head_top = V(0, -0.010, 0.110 * f_head);
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;  // left is +X (the performer faces -Y)
    const int sh = S(side == 0 ? SimSegment::kLeftShoulder : SimSegment::kRightShoulder);
    off[sh] = V(sx * 0.015 * f_shoulderw, -0.020, 0.130 * f_trunk);  // sternoclavicular joint
    off[sh + 1] = V(sx * 0.090 * f_shoulderw, 0.015, 0.010);  // glenohumeral joint
    off[sh + 2] = V(0, 0, -0.186 * f_uparm);                    // elbow
    off[sh + 3] = V(0, 0, -0.146 * f_forearm);                  // wrist
    m.end[sh + 3] = V(0, 0, -0.108 * f_hand);                   // finger tip
    const int up = S(side == 0 ? SimSegment::kLeftUpLeg : SimSegment::kRightUpLeg);
    off[up] = V(sx * 0.048 * f_hipw, 0, 0);  // hip joint centre
    off[up + 1] = V(0, 0, -thigh);           // knee
    off[up + 2] = V(0, 0, -shank);           // ankle
    m.end[up + 2] = V(0, -0.115 * f_foot, -0.030 * f_shank);  // toe tip
  }
  // Bone ends of the chain segments are their main child's origin.
  auto main_child = [](SimSegment s) -> int {
    switch (s) {
      case SimSegment::kHips: return S(SimSegment::kSpine);
      case SimSegment::kSpine: return S(SimSegment::kChest);
      case SimSegment::kChest: return S(SimSegment::kNeck);
      case SimSegment::kNeck: return S(SimSegment::kHead);
      case SimSegment::kLeftHand: case SimSegment::kRightHand: case SimSegment::kLeftFoot:
      case SimSegment::kRightFoot: case SimSegment::kHead: return -1;
      default: return int(s) + 1;
    }
  };
  for (int s = 0; s < kSimSegmentCount; ++s) {
    const int c = main_child(SimSegment(s));
    if (c >= 0) m.end[s] = off[c];
  }
  m.end[S(SimSegment::kHead)] = m.head_top;

  // Rescale so the rest standing height (floor to head top) is exactly the requested height.
  double top = off[0].z();
  for (SimSegment s : {SimSegment::kSpine, SimSegment::kChest, SimSegment::kNeck, SimSegment::kHead}) top += off[S(s)].z();
  top += m.head_top.z();
  const double H = o.height / top;  // metres per height unit
  for (auto& v : m.offset) v *= H;
  for (auto& v : m.end) v *= H;
  m.head_centre *= H;
  m.head_top *= H;
  m.height = o.height;
  m.blend = 0.012 * H;

  auto add = [&](SimSegment s, V a, V b, double ra, double rb, double girth, V axis = V::UnitY(), double squash = 1.0) {
    BodyPiece p;
    p.segment = s;
    p.a = a * H;
    p.b = b * H;
    p.ra = ra * girth * H;
    p.rb = rb * girth * H;
    p.squash_axis = axis.normalized();
    p.squash = squash;
    m.pieces.push_back(p);
  };
  const V X = V::UnitX(), Y = V::UnitY(), Z = V::UnitZ();
  const double hw = f_hipw, sw = f_shoulderw;
  // Torso, front-to-back flattened.
  add(SimSegment::kHips, V(-0.040 * hw, 0.005, 0.0), V(0.040 * hw, 0.005, 0.0), 0.056, 0.056, g_torso);
  // Buttocks. Their fold ends about where the thighs part (the crotch), 0.05 H below the hip joint
  // centres as in adults (ANSUR II crotch height ~0.48 H, Winter's hip joint 0.530 H).
  for (double sx : {-1.0, 1.0})
    add(SimSegment::kHips, V(sx * 0.045 * hw, 0.022, -0.005), V(sx * 0.047 * hw, 0.020, -0.020), 0.050, 0.042, g_torso);
  add(SimSegment::kHips, V(0, 0, 0.0), V(0, 0, 0.060), 0.080, 0.079, g_torso, Y, 0.72 * depth);
  add(SimSegment::kSpine, V(0, -0.012, 0.0), V(0, -0.012, 0.090 * f_trunk), 0.079, 0.083, g_torso, Y,
      (0.70 + belly) * depth);
  add(SimSegment::kChest, V(0, -0.005, 0.0), V(0, -0.005, 0.065 * f_trunk), 0.086 * sw, 0.088 * sw, g_torso, Y,
      0.68 * depth);
  add(SimSegment::kNeck, V(0, 0, -0.010), V(0, -0.008, 0.075 * f_neck), 0.034, 0.031, g_torso);
  // Head: cranium, jaw, nose (the nose marks the front).
  add(SimSegment::kHead, V(0, -0.015, 0.035 * f_head), V(0, -0.015, 0.055 * f_head), 0.055 * f_head, 0.053 * f_head,
      1.0, X, 0.80);
  add(SimSegment::kHead, V(0, -0.025, 0.005), V(0, -0.035, 0.030 * f_head), 0.034 * f_head, 0.036 * f_head, 1.0, X,
      0.90);
  add(SimSegment::kHead, V(0, -0.068, 0.038 * f_head), V(0, -0.068, 0.038 * f_head), 0.010, 0.010, 1.0);
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const SimSegment sh = side == 0 ? SimSegment::kLeftShoulder : SimSegment::kRightShoulder;
    const SimSegment arm = SimSegment(S(sh) + 1), fore = SimSegment(S(sh) + 2), hand = SimSegment(S(sh) + 3);
    add(sh, V(sx * 0.010 * sw, 0.020, -0.012), V(sx * 0.072 * sw, 0.020, -0.008), 0.034, 0.032, g_torso);
    // Upper arm: the deltoid's top stays at shoulder height while the arm hangs.
    add(arm, V(0, 0, -0.018), V(0, 0, -0.186 * f_uparm), 0.034, 0.025, g_limb);
    add(fore, V(0, 0, 0), V(0, 0, -0.146 * f_forearm), 0.025, 0.0165, g_limb);
    // Mitten hand, thin across the palm (palms face the thighs at rest).
    add(hand, V(0, 0, -0.015 * f_hand), V(0, 0, -0.083 * f_hand), 0.025 * f_hand, 0.021 * f_hand, 1.0, X, 0.36);
    const SimSegment up = side == 0 ? SimSegment::kLeftUpLeg : SimSegment::kRightUpLeg;
    const SimSegment leg = SimSegment(S(up) + 1), foot = SimSegment(S(up) + 2);
    // Thigh: its flesh at the top is centred over the femoral shaft, lateral of the hip joint (the
    // femoral neck angles the shaft outward), so the thighs part about 0.05 H below the hip joint
    // centres (the crotch) rather than sharing the joint's sphere.
    add(up, V(sx * 0.012, 0, -0.004), V(0, 0, -0.245 * f_thigh), 0.049, 0.034, g_limb);
    add(leg, V(0, 0, 0), V(0, 0, -0.246 * f_shank), 0.034, 0.021, g_limb);
    add(leg, V(0, 0.008, -0.050 * f_shank), V(0, 0.004, -0.140 * f_shank), 0.035, 0.029, g_limb);
    // Foot and toes: flattened top to bottom, soles at the floor at rest.
    const double a = 0.039 * f_shank;
    add(foot, V(0, 0.025 * f_foot, -a + 0.021 * 0.55), V(0, -0.075 * f_foot, -a + 0.026 * 0.55), 0.021, 0.026, 1.0,
        Z, 0.55);
    add(foot, V(0, -0.075 * f_foot, -a + 0.025 * 0.45), V(0, -0.097 * f_foot, -a + 0.017 * 0.45), 0.025, 0.017, 1.0,
        Z, 0.45);
  }
  // Skinning blend half-widths at each proximal joint (fraction of height).
  const std::array<double, kSimSegmentCount> blend{0.0,   0.035, 0.035, 0.025, 0.020, 0.020, 0.030, 0.025, 0.012, 0.020,
                                                   0.030, 0.025, 0.012, 0.035, 0.030, 0.020, 0.035, 0.030, 0.020};
  for (int s = 0; s < kSimSegmentCount; ++s) m.joint_blend[s] = blend[s] * H;
  return m;
}

}  // namespace hullcap::sim
