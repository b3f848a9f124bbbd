#include "sim/motion.h"

#include "common/input_error.h"
#include "sim/joint_limits.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace hullcap::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Anatomical degrees of freedom (degrees), left-side conventions; the right side is mirrored.
enum Dof {
  kPitch, kRoll, kYaw,  // pelvis: forward tilt, tilt towards the left, heading (turn left)
  kSpineFlex, kSpineBend, kSpineTwist,
  kChestFlex, kChestBend, kChestTwist,
  kNeckFlex, kNeckBend, kNeckTwist,
  kHeadFlex, kHeadBend, kHeadTwist,
  kArm0,  // per side: flexion, abduction, external rotation, elbow flexion, wrist flexion
  kLeg0 = kArm0 + 10,  // per side: hip flexion, abduction, external rotation, knee flexion, ankle plantarflexion, toe-out
  kDofCount = kLeg0 + 12
};
constexpr int kArmFlex = 0, kArmAbd = 1, kArmRot = 2, kElbow = 3, kWrist = 4;
constexpr int kHipFlex = 0, kHipAbd = 1, kHipRot = 2, kKnee = 3, kAnkle = 4, kToeOut = 5;
inline int Arm(int side, int dof) { return kArm0 + 5 * side + dof; }
inline int Leg(int side, int dof) { return kLeg0 + 6 * side + dof; }

using Angles = std::array<double, kDofCount>;

Angles Neutral() {
  Angles a{};
  for (int s = 0; s < 2; ++s) {
    a[Arm(s, kArmAbd)] = 7;
    a[Arm(s, kArmFlex)] = 3;
    a[Arm(s, kElbow)] = 10;
    a[Leg(s, kHipAbd)] = 2.5;
    a[Leg(s, kKnee)] = 2;
    a[Leg(s, kToeOut)] = 4;
  }
  return a;
}

Angles Lerp(const Angles& a, const Angles& b, double t) {
  Angles r;
  for (int i = 0; i < kDofCount; ++i) r[i] = a[i] + (b[i] - a[i]) * t;
  return r;
}

double Smooth(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Piecewise poses: holds key k from times[k] and blends to key k+1 over `blend` seconds before times[k+1].
Angles KeyframedAngles(const std::vector<std::pair<double, Angles>>& keys, double t, double blend) {
  if (t <= keys.front().first) return keys.front().second;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    const double t1 = keys[k + 1].first;
    if (t < t1) return Lerp(keys[k].second, keys[k + 1].second, Smooth((t - (t1 - blend)) / blend));
  }
  return keys.back().second;
}

// How the root is placed after the joint angles are set.
enum class Root {
  kPlanted,  // both feet kept flat; the ankles' midpoint stays over `place`
  kFree,     // pelvis over `place`; feet follow the legs
};

struct Frame {
  Angles a = Neutral();
  Root root = Root::kPlanted;
  Eigen::Vector2d place = Eigen::Vector2d::Zero();
  bool flat_feet = true;  // feet levelled to the heading (stance), overriding the ankle angles
};

Eigen::Quaterniond Swing(SimSegment s, double d0, double d1, double tw) {
  return ComposeSwingTwist(s, d0 * kDeg, d1 * kDeg, tw * kDeg);
}

SimPose ToPose(const Performer& performer, const Frame& f) {
  const Angles& a = f.a;
  SimPose p;
  auto& q = p.local_rotation;
  q[int(SimSegment::kHips)] = Swing(SimSegment::kHips, a[kPitch], a[kRoll], a[kYaw]);
  q[int(SimSegment::kSpine)] = Swing(SimSegment::kSpine, a[kSpineFlex], a[kSpineBend], a[kSpineTwist]);
  q[int(SimSegment::kChest)] = Swing(SimSegment::kChest, a[kChestFlex], a[kChestBend], a[kChestTwist]);
  q[int(SimSegment::kNeck)] = Swing(SimSegment::kNeck, a[kNeckFlex], a[kNeckBend], a[kNeckTwist]);
  q[int(SimSegment::kHead)] = Swing(SimSegment::kHead, a[kHeadFlex], a[kHeadBend], a[kHeadTwist]);
  for (int side = 0; side < 2; ++side) {
    const double m = side == 0 ? 1.0 : -1.0;  // mirror: swing Y and twist change sign on the right
    const int sh = side == 0 ? int(SimSegment::kLeftShoulder) : int(SimSegment::kRightShoulder);
    q[sh + 1] = Swing(SimSegment(sh + 1), -a[Arm(side, kArmFlex)], -m * a[Arm(side, kArmAbd)], m * a[Arm(side, kArmRot)]);
    q[sh + 2] = Swing(SimSegment(sh + 2), -a[Arm(side, kElbow)], 0, 0);
    q[sh + 3] = Swing(SimSegment(sh + 3), -a[Arm(side, kWrist)], 0, 0);
    const int up = side == 0 ? int(SimSegment::kLeftUpLeg) : int(SimSegment::kRightUpLeg);
    q[up] = Swing(SimSegment(up), -a[Leg(side, kHipFlex)], -m * a[Leg(side, kHipAbd)], m * a[Leg(side, kHipRot)]);
    q[up + 1] = Swing(SimSegment(up + 1), a[Leg(side, kKnee)], 0, 0);
    q[up + 2] = Swing(SimSegment(up + 2), a[Leg(side, kAnkle)], m * a[Leg(side, kToeOut)], 0);
  }
  if (f.flat_feet) {
    // Level each foot: its world rotation becomes the heading plus its toe-out.
    const PoseTruth t = performer.Truth(p);
    for (int side = 0; side < 2; ++side) {
      const double m = side == 0 ? 1.0 : -1.0;
      const int leg = side == 0 ? int(SimSegment::kLeftLeg) : int(SimSegment::kRightLeg);
      const Eigen::Quaterniond world(Eigen::AngleAxisd((a[kYaw] + m * a[Leg(side, kToeOut)]) * kDeg, Eigen::Vector3d::UnitZ()));
      q[leg + 1] = (t.segment_rotation[leg].conjugate() * world).normalized();
    }
  }
  // Place the root: horizontally by the rule, vertically so the lowest sole point touches the floor.
  p.root_position = Eigen::Vector3d::Zero();
  if (f.root == Root::kPlanted) {
    const PoseTruth t = performer.Truth(p);
    const Eigen::Vector3d mid =
        0.5 * (t.joint_position[int(SimSegment::kLeftFoot)] + t.joint_position[int(SimSegment::kRightFoot)]);
    p.root_position.head<2>() = f.place - mid.head<2>();
  } else {
    p.root_position.head<2>() = f.place;
  }
  p.root_position.z() = -performer.SoleHeight(p);
  return p;
}

// ---- The motions -------------------------------------------------------------------------------

Frame ScanPose() {
  Frame f;
  f.a = Angles{};
  for (int s = 0; s < 2; ++s) {
    f.a[Arm(s, kArmAbd)] = 40;  // A-pose: arms 40 degrees from the torso
    f.a[Arm(s, kElbow)] = 4;
    f.a[Leg(s, kHipAbd)] = 7;   // feet about shoulder width apart
  }
  return f;
}

Frame WalkInPlace(double t) {
  Frame f;
  f.root = Root::kFree;
  f.flat_feet = false;
  const double period = 1.1, ramp = Smooth(t / 0.8);
  const double phi = 2 * kPi * t / period;
  for (int s = 0; s < 2; ++s) {
    const double ph = phi + (s == 0 ? 0.0 : kPi);
    const double lift = ramp * std::pow(std::max(0.0, std::sin(ph)), 1.5);  // swing half of the cycle
    f.a[Leg(s, kHipFlex)] = 42 * lift;
    f.a[Leg(s, kKnee)] = 2 + 72 * lift;
    f.a[Leg(s, kAnkle)] = 22 * lift;
    // Arms swing opposite to the legs.
    f.a[Arm(s, kArmFlex)] = 3 - ramp * 18 * std::sin(ph);
    f.a[Arm(s, kElbow)] = 18 + ramp * 8 * std::max(0.0, -std::sin(ph));
  }
  f.a[kRoll] = ramp * 3 * std::sin(phi);
  f.a[kYaw] = ramp * 3 * std::cos(phi);
  f.a[kChestTwist] = -ramp * 4 * std::cos(phi);
  f.place = Eigen::Vector2d(0.015 * ramp * std::sin(phi), 0);
  return f;
}

// Walking a circle of 0.5 m radius around the volume centre, counter-clockwise.
Frame WalkPath(double t) {
  Frame f;
  f.root = Root::kFree;
  f.flat_feet = false;
  // Stride matched to the speed: the stance foot travels speed x stance time (60 % of the cycle).
  const double period = 1.2, speed = 0.55, radius = 0.5, ramp_time = 1.0;
  const double ramp = Smooth(t / ramp_time);
  // Distance along the path, speed ramping up smoothly from rest.
  const double s = t < ramp_time ? speed * (t * t * t / (ramp_time * ramp_time) - 0.5 * t * t * t * t / (ramp_time * ramp_time * ramp_time))
                                 : speed * (t - 0.5 * ramp_time);
  const double theta = s / radius - 0.5 * kPi;  // start at (0, -0.5)
  f.place = Eigen::Vector2d(radius * std::cos(theta), radius * std::sin(theta));
  f.a[kYaw] = (theta + kPi) / kDeg;
  while (f.a[kYaw] > 180) f.a[kYaw] -= 360;
  const double phase = t / period;
  for (int side = 0; side < 2; ++side) {
    double c = phase + (side == 0 ? 0.0 : 0.5);
    c -= std::floor(c);  // 0 = heel strike
    const double ph = 2 * kPi * c;
    f.a[Leg(side, kHipFlex)] = ramp * (4 + 13 * std::cos(ph));
    f.a[Leg(side, kKnee)] = 3 + ramp * (48 * std::exp(-std::pow((c - 0.72) / 0.12, 2)) + 10 * std::exp(-std::pow((c - 0.15) / 0.07, 2)));
    f.a[Leg(side, kAnkle)] = ramp * (12 * std::exp(-std::pow((c - 0.62) / 0.06, 2)) - 6 * std::exp(-std::pow((c - 0.02) / 0.06, 2)));
    f.a[Leg(side, kHipAbd)] = 2;
    f.a[Arm(side, kArmFlex)] = 3 - ramp * 14 * std::cos(ph);
    f.a[Arm(side, kElbow)] = 14;
  }
  f.a[kRoll] = ramp * 2.5 * std::sin(2 * kPi * phase);
  f.a[kChestTwist] = -ramp * 5 * std::cos(2 * kPi * phase);
  f.a[kSpineFlex] = 3;
  f.a[kHeadTwist] = 0;
  // Lean into the curve a little.
  f.a[kRoll] += ramp * 2.0;
  return f;
}

Frame Gestures(double t) {
  const Angles n = Neutral();
  Angles wave = n, reach = n, point = n, raise = n;
  constexpr int R = 1, L = 0;
  wave[Arm(R, kArmAbd)] = 100;
  wave[Arm(R, kArmRot)] = 65;
  wave[Arm(R, kElbow)] = 95;
  wave[kHeadTwist] = -10;
  reach[Arm(L, kArmFlex)] = 85;
  reach[Arm(L, kArmAbd)] = 10;
  reach[Arm(L, kElbow)] = 8;
  reach[kSpineFlex] = 10;
  reach[kChestFlex] = 8;
  reach[kChestTwist] = -10;
  point[Arm(R, kArmFlex)] = 75;
  point[Arm(R, kArmAbd)] = 35;
  point[Arm(R, kElbow)] = 2;
  point[Arm(R, kWrist)] = -10;
  point[kHeadTwist] = -25;
  point[kNeckTwist] = -10;
  for (int s = 0; s < 2; ++s) {
    raise[Arm(s, kArmAbd)] = 150;
    raise[Arm(s, kArmFlex)] = 20;
    raise[Arm(s, kElbow)] = 12;
  }
  raise[kHeadFlex] = -15;
  Frame f;
  f.a = KeyframedAngles({{0.0, n}, {0.9, wave}, {2.3, reach}, {3.6, point}, {4.9, raise}, {6.0, raise}}, t, 0.6);
  // The wave itself: upper-arm rotation swings the raised forearm side to side.
  const double w = Smooth((t - 0.9) / 0.3) * (1.0 - Smooth((t - 1.8) / 0.3));
  f.a[Arm(R, kArmRot)] += w * 20 * std::sin(2 * kPi * 2.2 * (t - 0.9));
  return f;
}

Frame SquatLift(double t) {
  const Angles n = Neutral();
  Angles down = n, up = n;
  down[kPitch] = 30;
  down[kSpineFlex] = 18;
  down[kChestFlex] = 10;
  down[kNeckFlex] = -25;
  down[kHeadFlex] = -15;
  for (int s = 0; s < 2; ++s) {
    down[Leg(s, kHipFlex)] = 105;  // thigh 75 degrees from vertical
    down[Leg(s, kKnee)] = 107;     // shin 32 degrees forward
    down[Leg(s, kHipAbd)] = 10;
    down[Leg(s, kToeOut)] = 10;
    down[Arm(s, kArmFlex)] = 55;
    down[Arm(s, kArmAbd)] = 12;
    down[Arm(s, kElbow)] = 12;
    up[Arm(s, kArmFlex)] = 40;   // holding the box at chest height
    up[Arm(s, kArmAbd)] = 14;
    up[Arm(s, kElbow)] = 88;
    up[Arm(s, kArmRot)] = -8;
  }
  Frame f;
  f.a = KeyframedAngles({{0.0, n}, {2.2, down}, {2.9, down}, {4.3, up}, {5.0, up}}, t, 1.4);
  return f;
}

Frame Turn(double t) {
  Frame f;
  f.root = Root::kFree;
  f.flat_feet = false;
  const double start = 0.5, end = 4.6;
  f.a[kYaw] = 360 * Smooth((t - start) / (end - start));
  while (f.a[kYaw] > 180) f.a[kYaw] -= 360;
  // Small alternating steps while turning.
  const double active = Smooth((t - start) / 0.4) * (1 - Smooth((t - end + 0.2) / 0.4));
  for (int s = 0; s < 2; ++s) {
    const double ph = 2 * kPi * 1.5 * t + (s == 0 ? 0.0 : kPi);
    const double lift = active * std::pow(std::max(0.0, std::sin(ph)), 1.5);
    f.a[Leg(s, kHipFlex)] = 20 * lift;
    f.a[Leg(s, kKnee)] = 2 + 36 * lift;
    f.a[Leg(s, kAnkle)] = 10 * lift;
    f.a[Arm(s, kArmAbd)] = 12;
    f.a[Arm(s, kElbow)] = 20;
  }
  f.a[kHeadTwist] = 12 * active;  // looking into the turn
  return f;
}

Frame ArmAgainstTorso(double t) {
  const Angles n = Neutral();
  constexpr int R = 1, L = 0;
  Angles one = n, both = n;
  // Right upper arm pressed into the side of the chest, forearm across the belly.
  one[Arm(R, kArmAbd)] = -2;
  one[Arm(R, kArmFlex)] = 23;
  one[Arm(R, kArmRot)] = -80;
  one[Arm(R, kElbow)] = 100;
  both = one;
  both[Arm(L, kArmAbd)] = 3;  // left arm hanging pressed against the left side
  both[Arm(L, kArmFlex)] = 2;
  both[Arm(L, kElbow)] = 6;
  Frame f;
  f.a = KeyframedAngles({{0.0, n}, {1.0, one}, {2.4, both}, {4.0, both}}, t, 0.8);
  f.a[kChestTwist] += 12 * std::sin(2 * kPi * t / 3.0);
  f.a[kHeadTwist] += 15 * std::sin(2 * kPi * t / 2.5);
  return f;
}

// A range-of-motion trial, as marker systems record one to find joint centres functionally: for
// 6 s both arms circle (abduction 15-80 degrees, flexion +-35) while the elbows bend 10-110
// degrees; the left leg swings and bends in the first half, the right in the second (hip flexion
// -25..45, abduction 0-25, knee 5-70), the standing leg straight, the trunk still.
Frame RangeOfMotion(double t) {
  Frame f;
  f.a = Neutral();
  const double w = 2 * kPi / 2.0;
  for (int s = 0; s < 2; ++s) {
    const double phase = s == 0 ? 0.0 : 0.5 * kPi;
    f.a[Arm(s, kArmAbd)] = 47.5 + 32.5 * std::sin(w * t + phase);
    f.a[Arm(s, kArmFlex)] = 35 * std::cos(w * t + phase);
    f.a[Arm(s, kArmRot)] = 20 * std::sin(0.5 * w * t);
    f.a[Arm(s, kElbow)] = 60 + 50 * std::sin(1.6 * w * t + phase);
    f.a[Arm(s, kWrist)] = 20 * std::sin(1.3 * w * t);
  }
  const int swing = t < 3.0 ? 0 : 1;
  const double u = t < 3.0 ? t : t - 3.0;
  // Ease in and out of each leg's swing over its 3 s.
  const double env = std::sin(kPi * std::clamp(u / 3.0, 0.0, 1.0));
  const double wl = 2 * w;  // the leg circles once a second
  f.a[Leg(swing, kHipFlex)] = env * (10 + 35 * std::sin(wl * u));
  f.a[Leg(swing, kHipAbd)] = 2.5 + env * 12.5 * (1 - std::cos(wl * u));
  f.a[Leg(swing, kHipRot)] = env * 15 * std::sin(0.5 * wl * u);
  f.a[Leg(swing, kKnee)] = 5 + env * 65 * 0.5 * (1 - std::cos(1.5 * wl * u));
  f.root = Root::kFree;
  f.flat_feet = false;
  return f;
}

}  // namespace

const char* MotionName(Motion m) {
  switch (m) {
    case Motion::kScanPose: return "scan";
    case Motion::kWalkInPlace: return "walk_in_place";
    case Motion::kWalkPath: return "walk_path";
    case Motion::kGestures: return "gestures";
    case Motion::kSquatLift: return "squat_lift";
    case Motion::kTurn: return "turn";
    case Motion::kArmAgainstTorso: return "arm_against_torso";
    case Motion::kRangeOfMotion: return "range_of_motion";
  }
  return "?";
}

Motion ParseMotion(const std::string& name) {
  for (Motion m : {Motion::kScanPose, Motion::kWalkInPlace, Motion::kWalkPath, Motion::kGestures, Motion::kSquatLift,
                   Motion::kTurn, Motion::kArmAgainstTorso, Motion::kRangeOfMotion})
    if (name == MotionName(m)) return m;
  throw InputError("unknown motion '" + name +
                   "' (use scan, walk_in_place, walk_path, gestures, squat_lift, turn, arm_against_torso or "
                   "range_of_motion)");
}

std::vector<Motion> AllPerformanceMotions() {
  return {Motion::kWalkInPlace, Motion::kWalkPath, Motion::kGestures, Motion::kSquatLift, Motion::kTurn,
          Motion::kArmAgainstTorso};
}

std::string ScanPoseOptions::Check() const {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(arm_abduction_deg, 0, 90)) return "scan pose: arm_abduction_deg must be 0 .. 90 degrees";
  if (!in(arm_flexion_deg, -30, 60)) return "scan pose: arm_flexion_deg must be -30 .. 60 degrees";
  if (!in(arm_rotation_deg, -80, 80)) return "scan pose: arm_rotation_deg must be -80 .. 80 degrees";
  if (!in(elbow_flexion_deg, 0, 120)) return "scan pose: elbow_flexion_deg must be 0 .. 120 degrees";
  if (!in(hip_abduction_deg, 0, 25)) return "scan pose: hip_abduction_deg must be 0 .. 25 degrees";
  if (!in(knee_flexion_deg, 0, 40)) return "scan pose: knee_flexion_deg must be 0 .. 40 degrees";
  if (!in(lean_deg, -15, 15)) return "scan pose: lean_deg must be -15 .. 15 degrees";
  if (!in(side_lean_deg, -10, 10)) return "scan pose: side_lean_deg must be -10 .. 10 degrees";
  if (!in(turn_deg, -45, 45)) return "scan pose: turn_deg must be -45 .. 45 degrees";
  if (!in(asymmetry, -0.3, 0.3)) return "scan pose: asymmetry must be -0.3 .. 0.3";
  return {};
}

SimPose ScanPoseWith(const Performer& performer, const ScanPoseOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) throw InputError(e);
  Frame f;
  f.a = Angles{};
  for (int s = 0; s < 2; ++s) {
    const double k = s == 0 ? 1 + o.asymmetry : 1 - o.asymmetry;
    f.a[Arm(s, kArmAbd)] = o.arm_abduction_deg * k;
    f.a[Arm(s, kArmFlex)] = o.arm_flexion_deg * k;
    f.a[Arm(s, kArmRot)] = o.arm_rotation_deg * k;
    f.a[Arm(s, kElbow)] = o.elbow_flexion_deg * k;
    f.a[Leg(s, kHipAbd)] = o.hip_abduction_deg * k;
    f.a[Leg(s, kKnee)] = o.knee_flexion_deg * k;
    f.a[Leg(s, kHipFlex)] = 0.5 * o.knee_flexion_deg * k;
  }
  f.a[kPitch] = o.lean_deg;
  f.a[kRoll] = o.side_lean_deg;
  f.a[kYaw] = o.turn_deg;
  return ToPose(performer, f);
}

int DefaultFrameCount(Motion m) {
  switch (m) {
    case Motion::kScanPose: return 30;
    case Motion::kWalkInPlace: return 120;
    case Motion::kWalkPath: return 150;
    case Motion::kGestures: return 180;
    case Motion::kSquatLift: return 150;
    case Motion::kTurn: return 150;
    case Motion::kArmAgainstTorso: return 120;
    case Motion::kRangeOfMotion: return 180;
  }
  return 100;
}

SimPose MotionPoseAt(Motion m, const Performer& performer, double t) {
  Frame f;
  switch (m) {
    case Motion::kScanPose: f = ScanPose(); break;
    case Motion::kWalkInPlace: f = WalkInPlace(t); break;
    case Motion::kWalkPath: f = WalkPath(t); break;
    case Motion::kGestures: f = Gestures(t); break;
    case Motion::kSquatLift: f = SquatLift(t); break;
    case Motion::kTurn: f = Turn(t); break;
    case Motion::kArmAgainstTorso: f = ArmAgainstTorso(t); break;
    case Motion::kRangeOfMotion: f = RangeOfMotion(t); break;
  }
  return ToPose(performer, f);
}

SimPose MotionPose(Motion m, const Performer& performer, int frame, double fps) {
  if (!(fps > 0)) throw InputError("motion: fps must be positive");
  return MotionPoseAt(m, performer, frame / fps);
}

}  // namespace hullcap::sim
