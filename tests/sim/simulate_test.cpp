#include "sim/simulate.h"
#include "sim_test_support.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/occupancy_io.h"
#include "session/session.h"
#include "tests/support/ground_truth_io.h"
#include "sim/occupancy.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <filesystem>
#include <map>
#include <sstream>

namespace hullcap::sim {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("hullcap_sim_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

SimulateOptions SmallSession(const std::string& dir) {
  SimulateOptions o;
  o.out_dir = dir;
  RingRigOptions ro;
  ro.width = 160;
  ro.height = 120;
  ro.cameras_per_ring = 4;
  o.rig = MakeRingRig(ro);
  o.motion = Motion::kGestures;
  o.frame_count = 3;
  o.first_frame = 30;
  o.clean_plate_frames = 2;
  o.truth_voxel_size = 0.02;
  o.performer.mesh_cell = 0.012;
  return o;
}

std::map<std::string, std::string> ReadTree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = ReadFile(e.path().string());
  return files;
}

TEST(Simulate, SameOptionsGiveByteIdenticalSessions) {
  TempDir a("a"), b("b"), c("c");
  int calls = 0, last_done = 0, last_total = 0;
  const SimulateResult ra = Simulate(SmallSession(a.path.string()), [&](int done, int total) {
    ++calls;
    EXPECT_EQ(done, last_done + 1);
    last_done = done;
    last_total = total;
  });
  EXPECT_EQ(ra.frames_written, 3);
  EXPECT_EQ(calls, 5);  // 3 framesets and 2 clean plates
  EXPECT_EQ(last_total, 5);
  Simulate(SmallSession(b.path.string()));
  const auto fa = ReadTree(a.path), fb = ReadTree(b.path);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between two runs";
  }
  // 8 cameras x (3 frames + 2 clean plates + 3 true silhouettes) + 3 occupancy + 3 truth files +
  // session.json + rig.json.
  EXPECT_EQ(fa.size(), 8u * 8u + 3u + 3u + 2u);
  // Another noise seed changes the images but not the truth.
  SimulateOptions oc = SmallSession(c.path.string());
  oc.seed = 2;
  Simulate(oc);
  const auto fc = ReadTree(c.path);
  EXPECT_NE(fa.at("frames/cam00/000030.png"), fc.at("frames/cam00/000030.png"));
  EXPECT_EQ(fa.at("ground_truth/silhouettes/cam00/000030.png"), fc.at("ground_truth/silhouettes/cam00/000030.png"));
  EXPECT_EQ(fa.at("ground_truth/joints.csv"), fc.at("ground_truth/joints.csv"));
}

TEST(Simulate, WritesAReadableSessionWithGroundTruth) {
  TempDir d("truth");
  const SimulateOptions o = SmallSession(d.path.string());
  Simulate(o);
  const Session s = Session::Open(d.path.string());
  EXPECT_EQ(s.info().kind, SessionKind::kPerformance);
  EXPECT_EQ(s.first_frame(), 30);
  EXPECT_EQ(s.info().frame_count, 3);
  SessionCheckOptions co;
  co.decode_images = true;
  const SessionCheck check = s.Check(co);
  EXPECT_TRUE(check.ok()) << check.Summary();
  EXPECT_EQ(s.CleanPlateCount(0), 2);

  const nlohmann::json truth = nlohmann::json::parse(ReadFile((d.path / "ground_truth/truth.json").string()));
  EXPECT_EQ(truth.at("motion"), "gestures");
  EXPECT_EQ(truth.at("segments").size(), std::size_t(kSimSegmentCount));
  EXPECT_EQ(truth.at("segments")[1].at("parent"), "Hips");
  const Performer performer(o.performer);
  EXPECT_DOUBLE_EQ(truth.at("segments")[6].at("bone_length").get<double>(), performer.BoneLength(SimSegment::kLeftArm));

  // joints.csv rows against the model, frame by frame.
  std::istringstream joints(ReadFile((d.path / "ground_truth/joints.csv").string()));
  std::string line;
  std::getline(joints, line);
  EXPECT_EQ(line, "frame,joint,x,y,z");
  int rows = 0;
  while (std::getline(joints, line)) {
    ++rows;
    std::istringstream row(line);
    std::string frame, name, x, y, z;
    std::getline(row, frame, ',');
    std::getline(row, name, ',');
    std::getline(row, x, ',');
    std::getline(row, y, ',');
    std::getline(row, z, ',');
    if (name == "LeftHand") {
      SimPose pose = MotionPose(o.motion, performer, std::stoi(frame));
      const Eigen::Vector3d p = performer.Truth(pose).joint_position[int(SimSegment::kLeftHand)];
      EXPECT_NEAR(std::stod(x), p.x(), 1e-6);
      EXPECT_NEAR(std::stod(y), p.y(), 1e-6);
      EXPECT_NEAR(std::stod(z), p.z(), 1e-6);
    }
  }
  EXPECT_EQ(rows, 3 * (kSimSegmentCount + 2));

  // The reader gives back every joint and rotation of the model.
  const GroundTruth g = LoadGroundTruth(d.path.string());
  EXPECT_EQ(g.motion, "gestures");
  EXPECT_EQ(g.first_frame, 30);
  EXPECT_EQ(g.frame_count, 3);
  ASSERT_EQ(g.segments.size(), std::size_t(kSimSegmentCount));
  EXPECT_EQ(g.segments[int(SimSegment::kLeftForeArm)].parent, "LeftArm");
  EXPECT_EQ(g.segments[0].parent, "");
  for (int f = 30; f < 33; ++f) {
    const PoseTruth t = performer.Truth(MotionPose(o.motion, performer, f));
    for (int s = 0; s < kSimSegmentCount; ++s) {
      const std::string name = SegmentName(SimSegment(s));
      EXPECT_LT((g.Joint(f, name) - t.joint_position[s]).norm(), 2e-6) << name;
      EXPECT_LT(g.segment_rotations.at(f).at(name).angularDistance(t.segment_rotation[s]), 1e-7) << name;
    }
    EXPECT_LT((g.Joint(f, "HeadTop") - t.head_top).norm(), 2e-6);
  }
  EXPECT_THROW(g.Joint(29, "Hips"), InputError);

  // True silhouettes and occupancy equal what the renderer and TrueOccupancy give for that frame.
  const SimPose pose = MotionPose(o.motion, performer, 31);
  const StudioRenderer renderer(o.rig, o.studio);
  const cv::Mat mask = cv::imread(TrueSilhouettePath(d.path.string(), "cam02", 31), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(mask.empty());
  EXPECT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(mask, renderer.Render(2, performer, pose, 0).true_mask, cv::NORM_INF), 0.0);
  const OccupancyGrid occ = LoadOccupancy(TrueOccupancyPath(d.path.string(), 31));
  const VoxelGrid grid = VoxelGrid::Over(o.rig.capture_volume, 0.02);
  EXPECT_EQ(occ.grid.dims, grid.dims);
  EXPECT_TRUE(occ.occupied == TrueOccupancy(performer.PosedMesh(pose), grid));
  EXPECT_GT(occ.OccupiedCount(), 4000);  // ~65 litres in 8-litre-per-thousand voxels
}

TEST(Simulate, BrokenGroundTruthIsReportedByFileAndLine) {
  TempDir d("broken");
  SimulateOptions o = SmallSession(d.path.string());
  o.frame_count = 1;
  o.clean_plate_frames = 0;
  o.truth_voxel_size = 0;
  o.write_true_silhouettes = false;
  Simulate(o);
  const std::string joints = (d.path / "ground_truth/joints.csv").string();
  std::string text = ReadFile(joints);
  text.replace(text.find("\n", text.find("\n") + 1), 1, "\n30,Spine,0.1,oops,0.3\n");
  WriteFileAtomically(joints, text);
  try {
    LoadGroundTruth(d.path.string());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joints.csv' line 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("oops"), std::string::npos) << e.what();
  }
  fs::remove(d.path / "ground_truth/truth.json");
  EXPECT_THROW(LoadGroundTruth(d.path.string()), InputError);
}

TEST(Simulate, OptionsAreChecked) {
  SimulateOptions o = SmallSession("");
  EXPECT_NE(o.Check().find("out_dir"), std::string::npos);
  o.out_dir = "/tmp/x";
  EXPECT_EQ(o.Check(), "");
  o.frame_count = 0;
  EXPECT_NE(o.Check().find("frame_count"), std::string::npos);
  o.frame_count = 3;
  o.performer.height = 3;
  EXPECT_NE(o.Check().find("performer.height"), std::string::npos);
  EXPECT_THROW(Simulate(o), InputError);
  o.performer.height = 1.8;
  o.studio.noise_sigma = -1;
  EXPECT_NE(o.Check().find("studio.noise_sigma"), std::string::npos);
}

TEST(Simulate, UnwritableFolderIsAnInputError) {
  SimulateOptions o = SmallSession("/proc/hullcap_cannot_write_here");
  EXPECT_THROW(Simulate(o), InputError);
}

}  // namespace
}  // namespace hullcap::sim
