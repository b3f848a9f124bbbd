#include "tests/support/synthetic_body.h"

#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double EllipsePerimeter(double a, double b) {
  return kPi * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));  // Ramanujan
}

// Samples one shape in its local frame, appended to the output arrays.
void SampleShape(const SegmentShape& s, double h, std::mt19937& rng, std::vector<Eigen::Vector3d>* p,
                 std::vector<Eigen::Vector3d>* n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double rc = std::min(s.rx, s.ry);
  const double len = s.z1 - s.z0;
  const double perim = EllipsePerimeter(s.rx, s.ry);
  // Elliptic cylinder.
  const int nz = std::max(1, int(std::ceil(len / h)));
  const int nt = std::max(3, int(std::ceil(perim / h)));
  for (int iz = 0; iz < nz; ++iz) {
    for (int it = 0; it < nt; ++it) {
      const double z = s.z0 + (iz + u(rng)) * len / nz;
      const double t = 2 * kPi * (it + u(rng)) / nt;
      p->emplace_back(s.cx + s.rx * std::cos(t), s.ry * std::sin(t), z);
      n->push_back(Eigen::Vector3d(std::cos(t) / s.rx, std::sin(t) / s.ry, 0).normalized());
    }
  }
  // Caps: half ellipsoids with semi-axes rx, ry, rc, in rings of elevation.
  const double mean_r = 0.5 * (s.rx + s.ry);
  const int nphi = std::max(1, int(std::ceil(0.5 * kPi * 0.5 * (mean_r + rc) / h)));
  for (int cap = 0; cap < 2; ++cap) {
    const double sign = cap == 0 ? 1.0 : -1.0;
    const double zc = cap == 0 ? s.z1 : s.z0;
    for (int ip = 0; ip < nphi; ++ip) {
      const double phi_mid = 0.5 * kPi * (ip + 0.5) / nphi;
      const int ring = std::max(1, int(std::ceil(perim * std::cos(phi_mid) / h)));
      for (int it = 0; it < ring; ++it) {
        const double phi = 0.5 * kPi * (ip + u(rng)) / nphi;
        const double t = 2 * kPi * (it + u(rng)) / ring;
        const double c = std::cos(phi), sn = std::sin(phi);
        p->emplace_back(s.cx + s.rx * c * std::cos(t), s.ry * c * std::sin(t), zc + sign * rc * sn);
        n->push_back(Eigen::Vector3d(c * std::cos(t) / s.rx, c * std::sin(t) / s.ry, sign * sn / rc).normalized());
      }
    }
  }
}

}  // namespace

std::string SyntheticBodyOptions::Check() const {
  if (!(height >= 1.0 && height <= 2.5)) return "'height' must be between 1.0 and 2.5 metres.";
  if (!(spacing > 0 && spacing <= 0.1)) return "'spacing' must be in (0, 0.1] metres.";
  if (!(arm_abduction_deg >= 0 && arm_abduction_deg <= 90)) return "'arm_abduction_deg' must be in [0, 90].";
  if (!(leg_abduction_deg >= 0 && leg_abduction_deg <= 30)) return "'leg_abduction_deg' must be in [0, 30].";
  if (!pelvis.allFinite()) return "'pelvis' is not finite.";
  return "";
}

bool SegmentShape::Contains(const Eigen::Vector3d& q, double margin) const {
  const double rc = std::min(rx, ry);
  const double dz = q.z() - std::clamp(q.z(), z0, z1);
  const double ax = rx + margin, ay = ry + margin, az = rc + margin;
  if (ax <= 0 || ay <= 0 || az <= 0) return false;
  const double x = q.x() - cx;
  return (x / ax) * (x / ax) + (q.y() / ay) * (q.y() / ay) + (dz / az) * (dz / az) <= 1.0;
}

SyntheticBody MakeSyntheticBody(const SyntheticBodyOptions& o) {
  const std::string problem = o.Check();
  if (!problem.empty()) throw InputError("synthetic body options: " + problem);
  SyntheticBody b;
  b.options = o;
  const double s = o.height / 1.75;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(o.facing_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Body-local reference coordinates: pelvis at 0, facing +Y, performer's right +X, up +Z.
  auto place = [&](const Eigen::Vector3d& local) -> Eigen::Vector3d { return o.pelvis + turn * (s * local); };
  std::array<Eigen::Vector3d, kHumanoidJointCount> L;
  using H = HumanoidJoint;
  L[int(H::kHips)] = {0, 0, 0};
  L[int(H::kSpine)] = {0, 0, 0.10};
  L[int(H::kChest)] = {0, 0, 0.25};
  L[int(H::kNeck)] = {0, 0, 0.50};
  L[int(H::kHead)] = {0, 0, 0.60};
  const double a = o.arm_abduction_deg * kDeg, g = o.leg_abduction_deg * kDeg;
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? -1.0 : 1.0;  // left is -X when facing +Y
    const int arm = side == 0 ? int(H::kLeftArm) : int(H::kRightArm);
    const Eigen::Vector3d arm_dir(x * std::sin(a), 0, -std::cos(a));
    L[arm] = {x * 0.19, 0, 0.47};
    L[arm + 1] = L[arm] + 0.29 * arm_dir;
    L[arm + 2] = L[arm + 1] + 0.26 * arm_dir;
    const int leg = side == 0 ? int(H::kLeftUpLeg) : int(H::kRightUpLeg);
    const Eigen::Vector3d leg_dir(x * std::sin(g), 0, -std::cos(g));
    L[leg] = {x * 0.09, 0, 0};
    L[leg + 1] = L[leg] + 0.43 * leg_dir;
    L[leg + 2] = L[leg + 1] + 0.42 * leg_dir;
    const Eigen::Vector3d hand_end = L[arm + 2] + 0.18 * arm_dir;
    const Eigen::Vector3d toe = L[leg + 2] + Eigen::Vector3d(0, 0.16, -0.05);
    if (side == 0) {
      b.landmarks.left_hand_end = place(hand_end);
      b.landmarks.left_toe = place(toe);
    } else {
      b.landmarks.right_hand_end = place(hand_end);
      b.landmarks.right_toe = place(toe);
    }
  }
  for (int i = 0; i < kHumanoidJointCount; ++i) b.landmarks.joint_centre[i] = place(L[i]);
  b.landmarks.head_top = place(Eigen::Vector3d(0, 0, 0.82));
  b.landmarks.forward = turn * Eigen::Vector3d::UnitY();
  b.landmarks.up = Eigen::Vector3d::UnitZ();
  b.model = BuildHumanoidModel(b.landmarks);

  auto shape = [s](double rx, double ry, double z0, double z1, double cx = 0.0) {
    SegmentShape sh;
    sh.cx = s * cx;
    sh.rx = s * rx;
    sh.ry = s * ry;
    sh.z0 = s * z0;
    sh.z1 = s * z1;
    return sh;
  };
  b.shapes.resize(kHumanoidJointCount);
  b.shapes[int(H::kHips)] = shape(0.11, 0.17, -0.10, 0.0);
  b.shapes[int(H::kSpine)] = shape(0.10, 0.15, 0.0, 0.15);
  b.shapes[int(H::kChest)] = shape(0.11, 0.17, 0.0, 0.16);
  b.shapes[int(H::kNeck)] = shape(0.07, 0.045, 0.0, 0.10);
  b.shapes[int(H::kHead)] = shape(0.10, 0.08, 0.07, 0.14);
  for (int arm : {int(H::kLeftArm), int(H::kRightArm)}) {
    b.shapes[arm] = shape(0.05, 0.04, 0.0, 0.29);
    b.shapes[arm + 1] = shape(0.042, 0.032, 0.0, 0.26);
    b.shapes[arm + 2] = shape(0.045, 0.018, 0.02, 0.16, 0.012);
  }
  for (int leg : {int(H::kLeftUpLeg), int(H::kRightUpLeg)}) {
    b.shapes[leg] = shape(0.08, 0.066, 0.0, 0.43);
    b.shapes[leg + 1] = shape(0.058, 0.046, 0.0, 0.42);
    b.shapes[leg + 2] = shape(0.03, 0.05, -0.03, 0.14, -0.012);
  }
  return b;
}

TemplateSurface SampleSyntheticSurface(const SyntheticBody& body, const BodyPose& pose, double spacing,
                                       std::uint32_t seed) {
  CheckPoseFitsModel(body.model, pose, "synthetic body pose");
  if (!(spacing > 0)) throw InputError("synthetic body: spacing must be positive.");
  const std::vector<Eigen::Isometry3d> wj = ForwardKinematics(body.model, pose);
  std::vector<Eigen::Isometry3d> jw(wj.size());
  for (std::size_t i = 0; i < wj.size(); ++i) jw[i] = wj[i].inverse(Eigen::Isometry);
  std::mt19937 rng(seed);
  TemplateSurface out;
  const int n = body.model.JointCount();
  for (int i = 0; i < n; ++i) {
    std::vector<Eigen::Vector3d> p, nn;
    SampleShape(body.shapes[i], spacing, rng, &p, &nn);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const Eigen::Vector3d w = wj[i] * p[k];
      bool inside = false;
      for (int j = 0; j < n && !inside; ++j)
        if (j != i && body.shapes[j].Contains(jw[j] * w, -1e-4)) inside = true;
      if (inside) continue;
      out.positions.push_back(w.cast<float>());
      out.normals.push_back((wj[i].linear() * nn[k]).normalized().cast<float>());
      out.segment.push_back(i);
    }
  }
  return out;
}

BodyTemplate MakeSyntheticTemplate(const SyntheticBody& body) {
  BodyTemplate t;
  t.model = body.model;
  t.surface = SampleSyntheticSurface(body, NeutralPose(body.model), body.options.spacing, body.options.seed);
  t.forward = body.landmarks.forward;
  t.up = body.landmarks.up;
  t.provenance.builder = "hullcap synthetic body";
  t.provenance.voxel_size = body.options.spacing;
  t.provenance.notes = "synthetic elliptic-capsule humanoid in an A-pose";
  return t;
}

BodyPose RandomPose(const SyntheticBody& body, const RandomPoseOptions& o, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const KinematicModel& m = body.model;
  BodyPose pose = NeutralPose(m);
  pose.root_position += Eigen::Vector3d(u(rng), u(rng), 0) * o.max_root_shift;
  pose.angles[0] = Eigen::Vector3d(u(rng) * o.max_root_turn_deg, u(rng) * o.max_root_tilt_deg,
                                   u(rng) * o.max_root_tilt_deg) * kDeg;
  for (int i = 1; i < m.JointCount(); ++i) {
    if (m.DofCount(i) == 1) {
      const JointLimit& l = m.joint(i).limits[0];
      const double mag = (o.min_hinge_deg + u01(rng) * (o.max_hinge_deg - o.min_hinge_deg)) * kDeg;
      // Hinges flex towards the side of their larger range (elbows positive, knees negative).
      pose.angles[i][0] = (l.max >= -l.min) ? mag : -mag;
    } else {
      for (int k = 0; k < m.DofCount(i); ++k) pose.angles[i][k] = u(rng) * o.max_joint_deg * kDeg;
    }
  }
  ClampToLimits(m, &pose);
  return pose;
}

}  // namespace hullcap
