#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

namespace hullcap {
namespace {

using nlohmann::json;

Rig SmallRig() {
  RingRigOptions o;
  o.width = 320;
  o.height = 240;
  return MakeRingRig(o);
}

// Parses `doc` and returns the InputError message (empty if it parsed).
std::string ErrorOf(const json& doc) {
  try {
    ParseRig(doc.dump(), "bad_rig.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

TEST(RigIo, RoundTripIsExact) {
  const Rig rig = SmallRig();
  const std::string path = (std::filesystem::temp_directory_path() / "hullcap_rig_roundtrip.json").string();
  SaveRig(rig, path);
  const Rig back = LoadRig(path);
  ASSERT_EQ(back.CameraCount(), rig.CameraCount());
  EXPECT_EQ(back.name, rig.name);
  EXPECT_EQ(back.capture_volume.min, rig.capture_volume.min);
  for (int i = 0; i < rig.CameraCount(); ++i) {
    const Camera &a = rig.cameras[i], &b = back.cameras[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.serial, b.serial);
    EXPECT_EQ(a.K, b.K);
    EXPECT_EQ(a.dist, b.dist);
    EXPECT_EQ(a.cam_from_world_R, b.cam_from_world_R);
    EXPECT_EQ(a.cam_from_world_t, b.cam_from_world_t);
  }
  std::filesystem::remove(path);
}

class RigValidation : public ::testing::Test {
 protected:
  json doc = json::parse(RigToJson(SmallRig()));
};

TEST_F(RigValidation, ValidDocumentParses) { EXPECT_EQ(ErrorOf(doc), ""); }

TEST_F(RigValidation, MissingFieldIsNamed) {
  doc["cameras"][2].erase("K");
  const std::string msg = ErrorOf(doc);
  EXPECT_NE(msg.find("bad_rig.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cam02"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'K'"), std::string::npos) << msg;
}

TEST_F(RigValidation, NonRotationIsRejected) {
  doc["cameras"][5]["R"][0] = 2.0;
  const std::string msg = ErrorOf(doc);
  EXPECT_NE(msg.find("cam05"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a rotation"), std::string::npos) << msg;
}

// A real calibration printed to 6 decimals is a rotation but for rounding: it is made exactly
// orthonormal and the correction is named; what is clearly not a rotation is still refused.
TEST_F(RigValidation, RoundedRotationIsOrthonormalisedAndNamed) {
  for (int k = 0; k < 9; ++k) {
    const double v = doc["cameras"][3]["R"][k].get<double>();
    doc["cameras"][3]["R"][k] = std::round(v * 1e6) / 1e6 + (k == 4 ? 2e-6 : 0.0);
  }
  std::vector<std::string> notes;
  const Rig rig = ParseRig(doc.dump(), "rounded_rig.json", &notes);
  const Eigen::Matrix3d& R = rig.cameras[3].cam_from_world_R;
  EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("cam03"), std::string::npos) << notes[0];
  EXPECT_NE(notes[0].find("rounded_rig.json"), std::string::npos) << notes[0];
  doc["cameras"][3]["R"][4] = doc["cameras"][3]["R"][4].get<double>() + 0.01;
  EXPECT_NE(ErrorOf(doc).find("not a rotation"), std::string::npos);
}

TEST_F(RigValidation, ReflectionIsRejected) {
  for (int k = 0; k < 3; ++k) doc["cameras"][1]["R"][k] = -doc["cameras"][1]["R"][k].get<double>();
  EXPECT_NE(ErrorOf(doc).find("not a rotation"), std::string::npos);
}

TEST_F(RigValidation, NonPositiveFocalIsRejected) {
  doc["cameras"][7]["K"][4] = 0.0;
  const std::string msg = ErrorOf(doc);
  EXPECT_NE(msg.find("cam07"), std::string::npos) << msg;
  EXPECT_NE(msg.find("focal"), std::string::npos) << msg;
}

TEST_F(RigValidation, CameraSeeingNothingIsRejected) {
  // Turn camera 3 around: it now looks away from the volume.
  for (int k = 0; k < 9; ++k)
    if (k % 3 != 1) doc["cameras"][3]["R"][k] = -doc["cameras"][3]["R"][k].get<double>();
  // Negate t consistently with the mirrored rows (x and z rows); keep the centre the same.
  doc["cameras"][3]["t"][0] = -doc["cameras"][3]["t"][0].get<double>();
  doc["cameras"][3]["t"][2] = -doc["cameras"][3]["t"][2].get<double>();
  const std::string msg = ErrorOf(doc);
  EXPECT_NE(msg.find("cam03"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sees none"), std::string::npos) << msg;
}

TEST_F(RigValidation, DuplicateNamesAreRejected) {
  doc["cameras"][4]["name"] = "cam01";
  const std::string msg = ErrorOf(doc);
  EXPECT_NE(msg.find("same name"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cam01"), std::string::npos) << msg;
}

TEST_F(RigValidation, DuplicateSerialsAreRejected) {
  doc["cameras"][4]["serial"] = doc["cameras"][0]["serial"];
  EXPECT_NE(ErrorOf(doc).find("same serial"), std::string::npos);
}

TEST_F(RigValidation, WrongFormatTagIsRejected) {
  doc["format"] = "something-else";
  EXPECT_NE(ErrorOf(doc).find("'format'"), std::string::npos);
}

TEST_F(RigValidation, WrongArrayLengthIsRejected) {
  doc["cameras"][0]["dist"] = {0.1, 0.2};
  const std::string msg = ErrorOf(doc);
  EXPECT_NE(msg.find("'dist'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cam00"), std::string::npos) << msg;
}

TEST_F(RigValidation, InvertedVolumeIsRejected) {
  doc["capture_volume"]["max"][2] = -1.0;
  EXPECT_NE(ErrorOf(doc).find("capture_volume"), std::string::npos);
}

TEST(RigIo, BrokenJsonNamesFile) {
  try {
    ParseRig("{\"format\": ", "broken.json");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("JSON"), std::string::npos);
  }
}

TEST(RigIo, MissingFileNamesFile) {
  try {
    LoadRig("/nonexistent/rig.json");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace hullcap
