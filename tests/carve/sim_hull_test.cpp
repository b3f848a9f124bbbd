// Accuracy against the simulator's ground truth: true silhouettes (StudioRenderer's true_mask) and
// true occupancy (sim::TrueOccupancy) on the same grid. The full per-motion table is printed by
// `bench_carve --accuracy`.
#include "carve/carve_frameset.h"
#include "carve/hull_accuracy.h"
#include "rigs/ring_rig.h"
#include "sim/motion.h"
#include "sim/occupancy.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace hullcap {
namespace {

struct SimFrame {
  std::vector<cv::Mat> masks;
  OccupancyGrid truth;
  sim::TriangleMesh mesh;
};

const Rig& StudioRig() {
  static const Rig rig = [] {
    RingRigOptions o;
    o.width = 640;
    o.height = 480;
    return MakeRingRig(o);
  }();
  return rig;
}

SimFrame RenderFrame(const sim::Performer& performer, sim::Motion motion, int frame) {
  const Rig& rig = StudioRig();
  sim::StudioOptions studio;
  studio.noise_sigma = 0;
  const sim::StudioRenderer renderer(rig, studio);
  const sim::SimPose pose = sim::MotionPose(motion, performer, frame);
  SimFrame f;
  for (const sim::RenderedView& v : renderer.RenderFrameset(performer, pose, 1)) f.masks.push_back(v.true_mask);
  f.mesh = performer.PosedMesh(pose);
  f.truth.grid = VoxelGrid::Over(rig.capture_volume, 0.01);
  f.truth.occupied = sim::TrueOccupancy(f.mesh, f.truth.grid);
  return f;
}

TEST(SimHull, ContainsTheBodyForEveryMotion) {
  const sim::Performer performer{sim::PerformerOptions{}};
  CarveOptions opt;
  opt.mesh = false;
  for (sim::Motion m : {sim::Motion::kScanPose, sim::Motion::kGestures, sim::Motion::kArmAgainstTorso}) {
    const SimFrame f = RenderFrame(performer, m, 20);
    const CarveResult r = CarveFrameset(StudioRig(), f.masks, opt);
    const HullAccuracy a = CompareToTruth(r.occupancy, f.truth);
    std::printf("%-20s %s\n", sim::MotionName(m), a.Summary().c_str());
    EXPECT_EQ(r.status, CarveStatus::kOk) << r.reason;
    EXPECT_GE(a.contained_fraction, 0.995) << sim::MotionName(m);
    EXPECT_GT(a.true_voxels, 40000);  // a body of ~60-80 litres
  }
}

TEST(SimHull, ToleratesAndNamesOneCorruptedSilhouette) {
  const sim::Performer performer{sim::PerformerOptions{}};
  SimFrame f = RenderFrame(performer, sim::Motion::kScanPose, 0);
  // Erase the left forearm and hand from one camera's silhouette (a keying failure on a limb).
  const int bad = 3;
  const Camera& cam = StudioRig().cameras[bad];
  std::vector<cv::Point> limb;
  const std::vector<int>& label = performer.VertexSegment();
  for (std::size_t v = 0; v < f.mesh.vertices.size(); ++v)
    if (label[v] == int(sim::SimSegment::kLeftForeArm) || label[v] == int(sim::SimSegment::kLeftHand)) {
      Eigen::Vector2d uv;
      if (cam.Project(f.mesh.vertices[v].cast<double>(), &uv)) limb.emplace_back(int(std::lround(uv.x())), int(std::lround(uv.y())));
    }
  ASSERT_GT(limb.size(), 20u);
  std::vector<cv::Point> hull;
  cv::convexHull(limb, hull);
  cv::fillConvexPoly(f.masks[bad], hull, cv::Scalar(0));
  cv::polylines(f.masks[bad], std::vector<std::vector<cv::Point>>{hull}, true, cv::Scalar(0), 3);

  CarveOptions strict;
  strict.mesh = strict.surface = false;
  const HullAccuracy a0 = CompareToTruth(CarveFrameset(StudioRig(), f.masks, strict).occupancy, f.truth);
  CarveOptions tolerant = strict;
  tolerant.max_rejections = 1;
  const CarveResult r1 = CarveFrameset(StudioRig(), f.masks, tolerant);
  const HullAccuracy a1 = CompareToTruth(r1.occupancy, f.truth);
  std::printf("strict   %s\ntolerant %s\n", a0.Summary().c_str(), a1.Summary().c_str());
  EXPECT_LT(a0.contained_fraction, 0.99);
  EXPECT_GE(a1.contained_fraction, 0.995);
  EXPECT_EQ(r1.suspect_camera, bad);
}

}  // namespace
}  // namespace hullcap
