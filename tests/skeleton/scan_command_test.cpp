// `hullcap scan` end to end: a simulated scan session (16-camera ring at 640x480, one frame), keyed
// by the keyer, carved at 5 mm by the session carver, and the template built from the carver's files;
// joints against the session's ground truth (ground_truth/joints.csv). Also: a session without hulls
// is told to key and carve, and a bad scan is a status with no template written.
#include "capture/keying/key_session.h"
#include "carve/hull_surface.h"
#include "carve/session_carver.h"
#include "carve/surface_cloud_io.h"
#include "common/input_error.h"
#include "session/occupancy_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "sim/simulate.h"
#include "skeleton/humanoid.h"
#include "skeleton/scan/scan_session.h"
#include "skeleton/template_io.h"
#include "tests/skeleton/scan_truth.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <unistd.h>

namespace hullcap {
namespace {

namespace fs = std::filesystem;

sim::PerformerOptions ScanPerformer() {
  sim::PerformerOptions po;
  po.height = 1.72;
  po.build = 0.5;
  po.seed = 3;
  return po;
}

// The scratch folder of this process (test programs may run in parallel); it goes when the tests end.
std::string Root() { return ::testing::TempDir() + "/scan_command_test_" + std::to_string(::getpid()); }

class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(Root()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

std::string Scratch(const std::string& name) { return Root() + "/" + name; }

// One simulated, keyed and carved scan session.
const std::string& ScanSessionDir() {
  static const std::string dir = [] {
    const std::string d = Scratch("session");
    fs::remove_all(d);
    RingRigOptions ro;
    ro.width = 640;
    ro.height = 480;
    sim::SimulateOptions so;
    so.out_dir = d;
    so.rig = MakeRingRig(ro);
    so.performer = ScanPerformer();
    so.motion = sim::Motion::kScanPose;
    so.frame_count = 1;
    so.clean_plate_frames = 4;
    so.truth_voxel_size = 0;  // the test compares joints, not hulls
    so.write_true_silhouettes = false;
    sim::Simulate(so);

    keying::KeySessionOptions ko;
    ko.tune_frames = 1;
    ko.preview_count = 0;
    const keying::KeySessionResult k = keying::KeySession(Session::Open(d), ko);
    EXPECT_EQ(k.flagged, 0) << k.Summary();

    SessionCarveOptions co;
    co.carve.voxel_size = 0.005;
    co.write_ply = false;  // the template builder needs the occupancy and the surface points
    co.carve.mesh = false;
    const SessionCarveResult c = CarveSession(d, co);
    EXPECT_EQ(c.flagged, 0) << c.Summary();
    return d;
  }();
  return dir;
}

// ground_truth/joints.csv rows of one frame: joint name -> world position.
std::map<std::string, Eigen::Vector3d> TrueJoints(const std::string& session, int frame) {
  std::ifstream in(session + "/ground_truth/joints.csv");
  std::map<std::string, Eigen::Vector3d> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string f, name, x, y, z;
    std::getline(s, f, ',');
    std::getline(s, name, ',');
    std::getline(s, x, ',');
    std::getline(s, y, ',');
    std::getline(s, z, ',');
    if (std::stoi(f) == frame) out[name] = Eigen::Vector3d(std::stod(x), std::stod(y), std::stod(z));
  }
  return out;
}

TEST(ScanCommand, TemplateFromAKeyedAndCarvedScanSessionMatchesTheTruth) {
  const std::string& dir = ScanSessionDir();
  std::vector<int> stages;
  const ScanSessionResult r = BuildSessionTemplate(dir, {}, [&](int done, int total) {
    EXPECT_EQ(total, 4);
    stages.push_back(done);
  });
  ASSERT_TRUE(r.ok()) << r.Summary();
  EXPECT_EQ(stages, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(r.frame, 0);
  EXPECT_EQ(r.template_path, dir + "/template/template.json");
  std::printf("%s", r.Summary().c_str());

  // The template file loads and knows where it came from.
  const BodyTemplate t = LoadTemplate(r.template_path);
  EXPECT_EQ(t.Check(), "");
  ASSERT_EQ(t.model.JointCount(), kHumanoidJointCount);
  EXPECT_EQ(t.provenance.scan_frame, 0);
  EXPECT_NEAR(t.provenance.voxel_size, 0.005, 1e-9);
  EXPECT_GT(t.surface.size(), 10000);

  // Joints against the session's ground truth, within the builder's limits.
  const std::map<std::string, Eigen::Vector3d> truth = TrueJoints(dir, 0);
  const sim::Performer performer(ScanPerformer());
  double mean = 0, worst = 0, bone_mean = 0;
  for (int j = 0; j < kHumanoidJointCount; ++j) {
    const char* name = sim::SegmentName(testing::SimSegmentOf(j));
    ASSERT_TRUE(truth.count(name)) << name;
    const double e = (t.model.joint(j).origin - truth.at(name)).norm();
    mean += e / kHumanoidJointCount;
    worst = std::max(worst, e);
    bone_mean += std::abs(t.model.bone_length(j) - performer.BoneLength(testing::SimSegmentOf(j))) / kHumanoidJointCount;
  }
  std::printf("carved scan: joints mean %.2f cm, max %.2f cm; bones mean %.2f cm\n", 100 * mean, 100 * worst,
              100 * bone_mean);
  EXPECT_LE(mean, 0.02);
  EXPECT_LE(worst, 0.05);
  EXPECT_LE(bone_mean, 0.015);
  EXPECT_NEAR(r.build.height, performer.options().height, 0.03);

  // The other outputs: a picture of the frontal view, the features, the options.
  const cv::Mat png = cv::imread(r.out_dir + "/scan.png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.rows, 2 * r.build.view.rows());
  const nlohmann::json f = nlohmann::json::parse(std::ifstream(r.out_dir + "/scan_features.json"));
  EXPECT_EQ(f["format"], "hullcap-scan-features/1");
  EXPECT_EQ(f["status"], "ok");
  ASSERT_TRUE(f["joints"].contains("LeftForeArm"));
  const auto& c = f["joints"]["LeftForeArm"]["centre"];
  EXPECT_LT((Eigen::Vector3d(c[0], c[1], c[2]) - t.model.joint(int(HumanoidJoint::kLeftForeArm)).origin).norm(), 1e-6);
  const nlohmann::json o = nlohmann::json::parse(std::ifstream(r.out_dir + "/scan_options.json"));
  EXPECT_EQ(o["format"], "hullcap-scan-options/1");
  EXPECT_EQ(o["frame"], -1);
}

// A scan session folder with a rig and no frames (enough for the hull checks).
std::string EmptySession(const std::string& name) {
  const std::string dir = Scratch(name);
  fs::remove_all(dir);
  SessionInfo info;
  info.kind = SessionKind::kScan;
  info.frame_count = 12;
  RingRigOptions ro;
  ro.width = 320;
  ro.height = 240;
  SessionWriter(dir, info, MakeRingRig(ro)).Finish();
  return dir;
}

TEST(ScanCommand, SessionWithoutHullsIsToldToKeyAndCarve) {
  const std::string dir = EmptySession("unkeyed");
  try {
    BuildSessionTemplate(dir);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hullcap key"), std::string::npos) << m;
    EXPECT_NE(m.find("hullcap carve"), std::string::npos) << m;
  }
  // A requested frame without a hull is named.
  // A hull of frame 2 only; frame 7 is asked for.
  fs::create_directories(dir + "/hulls");
  std::ofstream(dir + "/hulls/000002.occ") << "x";
  std::ofstream(dir + "/hulls/000002_surface.ply") << "x";
  ScanSessionOptions o;
  o.frame = 7;
  try {
    BuildSessionTemplate(dir, o);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000007"), std::string::npos) << e.what();
  }
}

TEST(ScanCommand, BadScanIsAStatusAndWritesNoTemplate) {
  // A hull that is no standing person: a 50 x 30 x 100 cm box on the floor.
  const std::string dir = EmptySession("box");
  OccupancyGrid box;
  box.grid = VoxelGrid::Over(Session::Open(dir).rig().capture_volume, 0.005);
  box.occupied.assign(std::size_t(box.grid.Count()), 0);
  for (int k = 0; k < box.grid.dims.z(); ++k)
    for (int j = 0; j < box.grid.dims.y(); ++j)
      for (int i = 0; i < box.grid.dims.x(); ++i) {
        const Eigen::Vector3d c = box.grid.Centre(i, j, k);
        if (std::abs(c.x()) < 0.25 && std::abs(c.y()) < 0.15 && c.z() < 1.0) box.occupied[std::size_t(box.grid.Index(i, j, k))] = 1;
      }
  fs::create_directories(dir + "/hulls");
  SaveOccupancy(box, dir + "/hulls/000006.occ");
  SaveSurfaceCloud(ExtractSurface(box), dir + "/hulls/000006_surface.ply");
  const ScanSessionResult r = BuildSessionTemplate(dir);
  EXPECT_EQ(r.frame, 6);  // the only hull, though the middle frame is 5
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.build.status, ScanStatus::kImplausibleBody) << ToString(r.build.status) << ": " << r.build.reason;
  EXPECT_FALSE(r.build.reason.empty());
  EXPECT_NE(r.Summary().find(r.build.reason), std::string::npos);
  EXPECT_TRUE(r.template_path.empty());
  EXPECT_FALSE(fs::exists(dir + "/template/template.json"));
  EXPECT_TRUE(fs::exists(dir + "/template/scan.png"));
  const nlohmann::json f = nlohmann::json::parse(std::ifstream(dir + "/template/scan_features.json"));
  EXPECT_EQ(f["status"], ToString(r.build.status));
}

}  // namespace
}  // namespace hullcap
