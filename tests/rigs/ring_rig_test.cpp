#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"

#include <gtest/gtest.h>

namespace hullcap {
namespace {

void ExpectEveryCameraSeesWholeVolume(const Rig& rig) {
  ASSERT_EQ(rig.CameraCount(), 16);
  for (const Camera& c : rig.cameras) EXPECT_DOUBLE_EQ(VisibleVolumeFraction(c, rig.capture_volume, 11), 1.0) << c.name;
}

TEST(RingRig, PresetStudio16SeesWholeVolume) {
  const Rig rig = LoadRig(std::string(HULLCAP_SOURCE_DIR) + "/rigs/studio16.json");
  EXPECT_EQ(rig.name, "studio16");
  EXPECT_EQ(rig.cameras[0].width, 1280);
  ExpectEveryCameraSeesWholeVolume(rig);
}

TEST(RingRig, PresetStudio16VgaSeesWholeVolume) {
  const Rig rig = LoadRig(std::string(HULLCAP_SOURCE_DIR) + "/rigs/studio16_640x480.json");
  EXPECT_EQ(rig.cameras[0].width, 640);
  EXPECT_EQ(rig.cameras[0].height, 480);
  ExpectEveryCameraSeesWholeVolume(rig);
}

TEST(RingRig, PresetsAreTheGeneratorsOutput) {
  const Rig file = LoadRig(std::string(HULLCAP_SOURCE_DIR) + "/rigs/studio16.json");
  const Rig gen = MakeRingRig(RingRigOptions{});
  ASSERT_EQ(file.CameraCount(), gen.CameraCount());
  for (int i = 0; i < gen.CameraCount(); ++i) {
    EXPECT_LT((file.cameras[i].K - gen.cameras[i].K).norm(), 1e-9);
    EXPECT_LT((file.cameras[i].Centre() - gen.cameras[i].Centre()).norm(), 1e-9);
  }
}

TEST(RingRig, CamerasAreOnTheRings) {
  const Rig rig = MakeRingRig(RingRigOptions{});
  for (int i = 0; i < rig.CameraCount(); ++i) {
    const Eigen::Vector3d C = rig.cameras[i].Centre();
    EXPECT_NEAR(C.head<2>().norm(), 3.5, 1e-9);
    EXPECT_NEAR(C.z(), i < 8 ? 0.8 : 2.2, 1e-9);
  }
}

TEST(RingRig, OptionsCheckNamesField) {
  RingRigOptions o;
  o.radius = -1;
  EXPECT_NE(o.Check().find("radius"), std::string::npos);
}

}  // namespace
}  // namespace hullcap
