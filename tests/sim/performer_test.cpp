#include "sim/body_model.h"
#include "sim/closed_surface.h"
#include "sim/motion.h"
#include "sim/performer.h"
#include "sim_test_support.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

#include <random>

namespace hullcap::sim {
namespace {

using testing::AveragePerformer;

void ExpectClosedSurface(const TriangleMesh& mesh, const std::string& what) {
  const MeshCheck c = CheckMesh(mesh);
  EXPECT_TRUE(c.Watertight()) << what << ": boundary " << c.boundary_edges << ", non-manifold edges "
                              << c.nonmanifold_edges << ", misoriented " << c.misoriented_edges
                              << ", non-manifold vertices " << c.nonmanifold_vertices << ", components "
                              << c.components;
  EXPECT_EQ(c.unused_vertices, 0) << what;
  EXPECT_EQ(c.euler, 2) << what;
  EXPECT_GT(c.signed_volume, 0.0) << what;
}

TEST(ClosedSurface, SphereIsClosedAndItsVolumeIsRight) {
  SampledField f;
  f.spacing = 0.01;
  f.points = Eigen::Vector3i(30, 30, 30);
  f.origin = Eigen::Vector3d::Constant(-0.145);
  f.value.resize(30 * 30 * 30);
  for (int k = 0; k < 30; ++k)
    for (int j = 0; j < 30; ++j)
      for (int i = 0; i < 30; ++i) {
        const Eigen::Vector3d p = f.origin + f.spacing * Eigen::Vector3d(i, j, k);
        f.value[i + 30 * (j + 30 * k)] = float(p.norm() - 0.1);
      }
  const TriangleMesh m = PolygoniseField(f);
  ExpectClosedSurface(m, "sphere");
  EXPECT_NEAR(SignedVolume(m), 4.0 / 3.0 * 3.14159265 * 1e-3, 0.02 * 4.19e-3);
}

TEST(ClosedSurface, AmbiguousFacesStayManifold) {
  // Random fields produce every ambiguous face and cube configuration.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  SampledField f;
  f.points = Eigen::Vector3i(12, 12, 12);
  f.value.resize(12 * 12 * 12);
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 12; ++i) {
        const bool border = i == 0 || j == 0 || k == 0 || i == 11 || j == 11 || k == 11;
        f.value[i + 12 * (j + 12 * k)] = border ? 1.0f : u(rng);
      }
  int components = 0;
  const TriangleMesh m = PolygoniseField(f, &components);
  const MeshCheck c = CheckMesh(m);
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.nonmanifold_edges, 0);
  EXPECT_EQ(c.misoriented_edges, 0);
  EXPECT_EQ(c.nonmanifold_vertices, 0);
  EXPECT_EQ(c.components, 1);
}

TEST(BodyModel, RoundConeDistanceIsExact) {
  // Against the distance to the union of spheres swept along the axis (which is the round cone).
  const Eigen::Vector3d a(0.1, -0.2, 0.3), b(0.4, 0.1, 0.2);
  const double ra = 0.08, rb = 0.03;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.5, 0.8);
  for (int n = 0; n < 400; ++n) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    double brute = 1e9;
    for (int i = 0; i <= 20000; ++i) {
      const double t = i / 20000.0;
      brute = std::min(brute, (p - (a + t * (b - a))).norm() - (ra + t * (rb - ra)));
    }
    // The swept union's boundary distance equals the minimum above outside the shape.
    if (brute > 0) EXPECT_NEAR(RoundConeDistance(p, a, b, ra, rb), brute, 2e-5);
    else EXPECT_LT(RoundConeDistance(p, a, b, ra, rb), 1e-9);
  }
}

TEST(Performer, RestSkinIsOneClosedSurface) {
  const Performer& p = AveragePerformer();
  const TriangleMesh rest = p.PosedMesh(p.RestPose());
  ExpectClosedSurface(rest, "rest pose");
  EXPECT_GT(rest.triangles.size(), 20000u);
  EXPECT_LT(rest.triangles.size(), 80000u);
  EXPECT_EQ(int(p.VertexSegment().size()), p.VertexCount());
}

TEST(Performer, PosedSkinsAreClosedInEveryMotion) {
  const Performer& p = AveragePerformer();
  const double rest_volume = SignedVolume(p.PosedMesh(p.RestPose()));
  std::vector<Motion> motions = AllPerformanceMotions();
  motions.push_back(Motion::kScanPose);
  for (Motion m : motions) {
    const int n = DefaultFrameCount(m);
    for (int f : {0, n / 3, (2 * n) / 3, n - 1}) {
      const std::string what = std::string(MotionName(m)) + " frame " + std::to_string(f);
      const TriangleMesh mesh = p.PosedMesh(MotionPose(m, p, f));
      ExpectClosedSurface(mesh, what);
      // Skinning keeps the volume within a few percent (self-overlap where limbs press counts twice).
      EXPECT_NEAR(SignedVolume(mesh) / rest_volume, 1.0, 0.06) << what;
    }
  }
}

TEST(Performer, ProportionsFollowTheRequestedHeight) {
  for (double h : {1.5, 1.75, 2.0}) {
    PerformerOptions o;
    o.height = h;
    o.mesh_cell = 0.012;
    const Performer p(o);
    const PoseTruth t = p.Truth(p.RestPose());
    // Joint heights as fractions of standing height (Winter): knee ~0.285, hip ~0.53, shoulder ~0.81.
    EXPECT_NEAR(t.joint_position[int(SimSegment::kLeftLeg)].z() / h, 0.285, 0.02) << h;
    EXPECT_NEAR(t.joint_position[int(SimSegment::kLeftUpLeg)].z() / h, 0.53, 0.025) << h;
    EXPECT_NEAR(t.joint_position[int(SimSegment::kLeftArm)].z() / h, 0.81, 0.025) << h;
    EXPECT_NEAR(p.BoneLength(SimSegment::kLeftArm) / h, 0.186, 0.012) << h;
    EXPECT_NEAR(p.BoneLength(SimSegment::kLeftForeArm) / h, 0.146, 0.01) << h;
    EXPECT_NEAR(p.BoneLength(SimSegment::kLeftUpLeg) / h, 0.245, 0.015) << h;
    EXPECT_NEAR(p.BoneLength(SimSegment::kLeftLeg) / h, 0.246, 0.015) << h;
    // The skeleton's head top is at the standing height; the skin within a centimetre of it.
    EXPECT_NEAR(t.head_top.z(), h, 0.012) << h;
    const TriangleMesh rest = p.PosedMesh(p.RestPose());
    float lo = 1e9f, hi = -1e9f;
    for (const auto& v : rest.vertices) lo = std::min(lo, v.z()), hi = std::max(hi, v.z());
    EXPECT_NEAR(lo, 0.0, 1e-6) << h;
    EXPECT_NEAR(hi - lo, h, 0.015) << h;
    // Left and right are mirror images.
    for (SimSegment s : {SimSegment::kLeftArm, SimSegment::kLeftHand, SimSegment::kLeftUpLeg, SimSegment::kLeftFoot}) {
      const SimSegment r = SimSegment(int(s) + (int(s) < int(SimSegment::kLeftUpLeg) ? 4 : 3));
      const Eigen::Vector3d l = t.joint_position[int(s)], q = t.joint_position[int(r)];
      EXPECT_NEAR(l.x(), -q.x(), 1e-9);
      EXPECT_NEAR(l.y(), q.y(), 1e-9);
      EXPECT_NEAR(l.z(), q.z(), 1e-9);
    }
  }
}

TEST(Performer, JointCentresLieInsideTheSkin) {
  const Performer& p = AveragePerformer();
  const SimPose rest = p.RestPose();
  const TriangleMesh mesh = p.PosedMesh(rest);
  const PoseTruth t = p.Truth(rest);
  for (int s = 0; s < kSimSegmentCount; ++s)
    EXPECT_NEAR(testing::WindingNumber(mesh, t.joint_position[s]), 1.0, 1e-6) << SegmentName(SimSegment(s));
  EXPECT_NEAR(testing::WindingNumber(mesh, t.head_centre), 1.0, 1e-6);
}

TEST(Performer, BuildChangesVolumeAndSeedVariesProportionsSlightly) {
  double previous = 0;
  for (double build : {0.0, 0.5, 1.0}) {
    PerformerOptions o;
    o.build = build;
    o.mesh_cell = 0.012;
    const Performer q(o);
    const double v = SignedVolume(q.PosedMesh(q.RestPose()));
    EXPECT_GT(v, previous * 1.08) << build;
    previous = v;
  }
  PerformerOptions a, b;
  a.mesh_cell = b.mesh_cell = 0.012;
  b.seed = 2;
  const Performer pa(a), pa2(a), pb(b);
  bool any_different = false;
  for (int s = 1; s < kSimSegmentCount; ++s) {
    const SimSegment seg = SimSegment(s);
    EXPECT_EQ(pa.BoneLength(seg), pa2.BoneLength(seg));
    EXPECT_NEAR(pb.BoneLength(seg) / pa.BoneLength(seg), 1.0, 0.12) << SegmentName(seg);
    any_different |= pb.BoneLength(seg) != pa.BoneLength(seg);
  }
  EXPECT_TRUE(any_different);
}

TEST(Performer, LabelsAndColoursFollowTheBody) {
  const Performer& p = AveragePerformer();
  const TriangleMesh mesh = p.PosedMesh(p.RestPose());
  const PoseTruth t = p.Truth(p.RestPose());
  const auto& label = p.VertexSegment();
  // Every vertex is near the bone of its label (within the thickest girth).
  for (int v = 0; v < p.VertexCount(); v += 7) {
    const int s = label[v];
    const Eigen::Vector3d a = t.joint_position[s], b = t.segment_end[s], x = mesh.vertices[v].cast<double>();
    const double u = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_LT((x - (a + u * (b - a))).norm(), 0.25) << SegmentName(SimSegment(s));
  }
  // Navy trousers: darker and bluer than the default's grey, but not screen blue (B > 2 G).
  PerformerOptions navy;
  navy.clothing = Clothing::kNavyTrousers;
  navy.mesh_cell = 0.012;
  const Performer pn(navy);
  for (int v = 0; v < pn.VertexCount(); ++v)
    if (pn.VertexSegment()[v] == int(SimSegment::kLeftUpLeg)) {
      const Eigen::Vector3f c = pn.VertexColour(v);
      EXPECT_LT(c.sum(), 200.0f);
      EXPECT_GT(c.x(), c.z());
      break;
    }
}

TEST(Performer, OptionsAreChecked) {
  PerformerOptions o;
  EXPECT_EQ(o.Check(), "");
  o.height = 2.3;
  EXPECT_NE(o.Check().find("height"), std::string::npos);
  EXPECT_THROW(Performer{o}, InputError);
  o = PerformerOptions{};
  o.build = -1;
  EXPECT_NE(o.Check().find("build"), std::string::npos);
  EXPECT_EQ(ParseClothing("navy_trousers"), Clothing::kNavyTrousers);
  EXPECT_THROW(ParseClothing("tuxedo"), InputError);
}

}  // namespace
}  // namespace hullcap::sim
