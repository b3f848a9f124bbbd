// Imports of other tools' calibration files: files in each tool's own layout are read with the right
// fields and units, and export -> import round trips reproduce the rig.
#include "rigs/calibration/rig_interchange.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace hullcap {
namespace fs = std::filesystem;
namespace {

class RigInterchange : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("hullcap_interchange_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    RingRigOptions o;
    o.width = 640;
    o.height = 480;
    o.k3 = 0.004;  // exercise the fifth coefficient
    rig = MakeRingRig(o);
  }
  void TearDown() override { fs::remove_all(dir); }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir / name, std::ios::binary) << text; }
  RigImportOptions SameVolume() const {
    RigImportOptions o;
    o.capture_volume = rig.capture_volume;
    o.name = rig.name;
    return o;
  }
  void ExpectSameRig(const Rig& a, const Rig& b, double tol_t = 1e-9) {
    ASSERT_EQ(a.CameraCount(), b.CameraCount());
    for (int c = 0; c < a.CameraCount(); ++c) {
      const Camera &x = a.cameras[c], &y = b.cameras[c];
      EXPECT_EQ(x.name, y.name);
      EXPECT_EQ(x.width, y.width);
      EXPECT_EQ(x.height, y.height);
      EXPECT_NEAR((x.K - y.K).norm(), 0, 1e-7) << x.name;
      for (int i = 0; i < 5; ++i) EXPECT_NEAR(x.dist[i], y.dist[i], 1e-10) << x.name << " dist " << i;
      EXPECT_NEAR((x.cam_from_world_R - y.cam_from_world_R).norm(), 0, 1e-9) << x.name;
      EXPECT_NEAR((x.cam_from_world_t - y.cam_from_world_t).norm(), 0, tol_t) << x.name;
    }
  }
  fs::path dir;
  Rig rig;
};

TEST_F(RigInterchange, EasyMocapRoundTrip) {
  ExportEasyMocap(rig, dir.string());
  const RigImport back = ImportEasyMocap((dir / "intri.yml").string(), (dir / "extri.yml").string(), SameVolume());
  ExpectSameRig(rig, back.rig);
  EXPECT_TRUE(back.warnings.empty());
}

TEST_F(RigInterchange, PanopticRoundTripInCentimetres) {
  ExportPanoptic(rig, (dir / "calibration_test.json").string());
  const RigImport back = ImportPanoptic((dir / "calibration_test.json").string(), SameVolume());
  ExpectSameRig(rig, back.rig, 1e-9);
}

TEST_F(RigInterchange, TomlRoundTrip) {
  ExportCalibrationToml(rig, (dir / "Calib.toml").string());
  const RigImport back = ImportCalibrationToml((dir / "Calib.toml").string(), SameVolume());
  ExpectSameRig(rig, back.rig);
}

// As EasyMocap's FileStorage writer lays it out (CRLF, 6 decimals, names quoted, R_ a Rodrigues vector).
TEST_F(RigInterchange, ReadsEasyMocapLayout) {
  Write("intri.yml",
        "%YAML:1.0\r\n---\r\nnames:\r\n  - \"01\"\r\n  - \"02\"\r\n"
        "K_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 3\r\n  dt: d\r\n"
        "  data: [1000.000000, 0.000000, 960.000000, 0.000000, 1001.500000, 540.000000, 0.000000, 0.000000, 1.000000]\r\n"
        "dist_01: !!opencv-matrix\r\n  rows: 1\r\n  cols: 5\r\n  dt: d\r\n  data: [-0.100000, 0.020000, 0.001000, 0.000000, 0.000000]\r\n"
        "H_01: 1080\r\nW_01: 1920\r\n"
        "K_02: !!opencv-matrix\r\n  rows: 3\r\n  cols: 3\r\n  dt: d\r\n"
        "  data: [1100.000000, 0.000000, 955.000000, 0.000000, 1100.000000, 545.000000, 0.000000, 0.000000, 1.000000]\r\n"
        "dist_02: !!opencv-matrix\r\n  rows: 1\r\n  cols: 5\r\n  dt: d\r\n  data: [0.000000, 0.000000, 0.000000, 0.000000, 0.000000]\r\n"
        "H_02: 1080\r\nW_02: 1920\r\n");
  // Camera 01 at (0, -4, 1.5) looking along +Y (world Z up); camera 02 at (4, 0, 1.5) looking along -X.
  Write("extri.yml",
        "%YAML:1.0\r\n---\r\nnames:\r\n  - \"01\"\r\n  - \"02\"\r\n"
        "R_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n  data: [1.570796, 0.000000, 0.000000]\r\n"
        "Rot_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 3\r\n  dt: d\r\n  data: [1, 0, 0, 0, 0, -1, 0, 1, 0]\r\n"
        "T_01: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n  data: [0.000000, 1.500000, 4.000000]\r\n"
        "R_02: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n  data: [1.209200, 1.209200, -1.209200]\r\n"
        "T_02: !!opencv-matrix\r\n  rows: 3\r\n  cols: 1\r\n  dt: d\r\n  data: [0.000000, 1.500000, 4.000000]\r\n");
  const RigImport r = ImportEasyMocap((dir / "intri.yml").string(), (dir / "extri.yml").string(), {});
  ASSERT_EQ(r.rig.CameraCount(), 2);
  const Camera& c1 = r.rig.cameras[0];
  EXPECT_EQ(c1.name, "01");
  EXPECT_EQ(c1.width, 1920);
  EXPECT_EQ(c1.height, 1080);
  EXPECT_DOUBLE_EQ(c1.fy(), 1001.5);
  EXPECT_DOUBLE_EQ(c1.dist[0], -0.1);
  EXPECT_NEAR((c1.Centre() - Eigen::Vector3d(0, -4, 1.5)).norm(), 0, 1e-5);
  EXPECT_NEAR((r.rig.cameras[1].Centre() - Eigen::Vector3d(4, 0, 1.5)).norm(), 0, 1e-3);
  // The estimated capture volume surrounds the point both optical axes pass through, the origin area.
  EXPECT_TRUE(r.rig.capture_volume.Contains(Eigen::Vector3d(0, 0, 1.5)));
  EXPECT_FALSE(r.warnings.empty());  // the volume was estimated
}

// The Panoptic layout: nested K/R, t as a column in centimetres, a world with -Y up.
TEST_F(RigInterchange, ReadsPanopticLayout) {
  Write("calibration_seq.json", R"({"calibDataSource": "160906_calib",
    "cameras": [
      {"name": "00_00", "type": "hd", "resolution": [1920,1080], "panel": 0, "node": 0,
       "K": [[1632.8,0,943.554],[0,1628.61,555.893],[0,0,1]],
       "distCoef": [-0.217919,0.178319,0.000243348,0.000605667,0.0566046],
       "R": [[1,0,0],[0,1,0],[0,0,1]], "t": [[0],[150],[400]]},
      {"name": "01_01", "type": "vga", "resolution": [640,480], "panel": 1, "node": 1,
       "K": [[745,0,320],[0,745,240],[0,0,1]], "distCoef": [0,0,0,0,0],
       "R": [[1,0,0],[0,1,0],[0,0,1]], "t": [[0],[150],[400]]}]})");
  RigImportOptions o;
  o.up_axis = "-y";
  o.panoptic_type = "hd";
  const RigImport r = ImportPanoptic((dir / "calibration_seq.json").string(), o);
  ASSERT_EQ(r.rig.CameraCount(), 1);
  const Camera& c = r.rig.cameras[0];
  EXPECT_EQ(c.name, "00_00");
  EXPECT_EQ(c.width, 1920);
  EXPECT_DOUBLE_EQ(c.dist[4], 0.0566046);
  // Centre in the file's frame: -R^T t = (0, -1.5, -4) m; with -Y up that is 1.5 m above the floor, Y' = -4.
  EXPECT_NEAR((c.Centre() - Eigen::Vector3d(0, -4.0, 1.5)).norm(), 0, 1e-9);
  EXPECT_NEAR(c.cam_from_world_R.row(1).dot(Eigen::Vector3d(0, 0, -1)), 1.0, 1e-12);  // image down = world down
}

// Pose2Sim's Calib.toml layout (portrait cameras: size = [width, height]); [metadata] is not a camera.
TEST_F(RigInterchange, ReadsPose2SimLayout) {
  Write("Calib.toml",
        "[cam_2]\nname = \"cam_02\"\nsize = [ 1088.0, 1920.0]\n"
        "matrix = [ [ 1673.7, 0.0, 534.5], [ 0.0, 1673.8, 963.2], [ 0.0, 0.0, 1.0]]\n"
        "distortions = [ -0.00074, 0.00213, 1.5e-05, 4.5e-06]\n"
        "rotation = [ 1.34975875, 1.5963809, -1.19832858]\ntranslation = [ -0.11152829, 0.77661848, 3.06755196]\n"
        "fisheye = false\n\n"
        "[cam_10]\nname = \"cam_10\"\nsize = [ 1088.0, 1920.0]\n"
        "matrix = [ [ 1681.2, 0.0, 532.9], [ 0.0, 1681.0, 948.1], [ 0.0, 0.0, 1.0]]\n"
        "distortions = [ -0.00072, 0.00218, 9.5e-06, 1.07e-05]\n"
        "rotation = [ 1.68827548, 1.04832205, -0.41955852]\ntranslation = [ 0.32110489, 0.95633206, 2.89071305]\n"
        "fisheye = false\n\n[metadata]\nadjusted = false\nerror = 0.0\n");
  const RigImport r = ImportCalibrationToml((dir / "Calib.toml").string(), {});
  ASSERT_EQ(r.rig.CameraCount(), 2);
  EXPECT_EQ(r.rig.cameras[0].name, "cam_02");  // natural order: cam_2 before cam_10
  EXPECT_EQ(r.rig.cameras[0].width, 1088);
  EXPECT_EQ(r.rig.cameras[0].height, 1920);
  EXPECT_DOUBLE_EQ(r.rig.cameras[0].dist[3], 4.5e-06);
  EXPECT_DOUBLE_EQ(r.rig.cameras[0].dist[4], 0.0);
  const Eigen::Matrix3d R = RotationFromRodrigues({1.34975875, 1.5963809, -1.19832858});
  EXPECT_NEAR((r.rig.cameras[0].cam_from_world_R - R).norm(), 0, 1e-12);
  EXPECT_NEAR((RodriguesFromRotation(R) - Eigen::Vector3d(1.34975875, 1.5963809, -1.19832858)).norm(), 0, 1e-9);
}

TEST_F(RigInterchange, BrokenFilesNameTheProblem) {
  Write("bad.toml", "[cam_1]\nname = \"a\"\nmatrix = [[1,0,0],[0,1,0]]\n");
  try {
    ImportCalibrationToml((dir / "bad.toml").string(), {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("[cam_1]"), std::string::npos) << e.what();
  }
  Write("fish.toml", "[cam_1]\nname = \"a\"\nsize = [10, 10]\nmatrix = [[1,0,5],[0,1,5],[0,0,1]]\n"
                     "distortions = [0,0,0,0]\nrotation = [0,0,0]\ntranslation = [0,0,0]\nfisheye = true\n");
  EXPECT_THROW(ImportCalibrationToml((dir / "fish.toml").string(), {}), InputError);
  Write("nocams.json", R"({"calibDataSource": "x"})");
  EXPECT_THROW(ImportPanoptic((dir / "nocams.json").string(), {}), InputError);
  EXPECT_THROW(ImportEasyMocap((dir / "missing.yml").string(), (dir / "missing.yml").string(), {}), InputError);
}

}  // namespace
}  // namespace hullcap
