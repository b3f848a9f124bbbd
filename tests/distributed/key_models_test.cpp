// The keyer models a distributed run builds once and shares (capture/keying/camera_model_wire.h,
// studio_app/distributed/shared_work.h): a decoded model keys bit for bit as the one built here, and
// bad bytes are a sentence, not a model.
#include "capture/keying/camera_model_wire.h"
#include "capture/keying/key_frame.h"
#include "capture/keying/key_session.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "studio_app/distributed/shared_work.h"
#include "tests/keying/synthetic_studio.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace hullcap::distributed {
namespace {
namespace fs = std::filesystem;
using keying::testing::RenderSyntheticCleanPlates;
using keying::testing::RenderSyntheticView;
using keying::testing::SyntheticStudioOptions;

class KeyModelSharing : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("hullcap_key_models_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    RingRigOptions ro;
    ro.width = 320;
    ro.height = 240;
    ro.cameras_per_ring = 3;
    ro.ring_heights = {1.2};
    const Rig rig = MakeRingRig(ro);
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = kFrames;
    SessionWriter w(dir_, info, rig);
    SyntheticStudioOptions so;
    for (int c = 0; c < 3; ++c) {
      // Camera 1: 8 plates (a warning); camera 2: none (chroma-only).
      if (c != 2)
        for (const cv::Mat& p : RenderSyntheticCleanPlates(so, c == 1 ? 8 : 20, 70 * c + 1)) w.WriteCleanPlate(c, plates_[c]++, p);
      for (int f = 0; f < kFrames; ++f) {
        so.figure_x = 0.3 + 0.07 * f;
        w.WriteFrame(c, f, RenderSyntheticView(so, 500 * c + f).image);
      }
    }
    w.Finish();
  }
  void TearDown() override { fs::remove_all(dir_); }

  static constexpr int kFrames = 4;
  std::string dir_;
  int plates_[3] = {0, 0, 0};
};

TEST_F(KeyModelSharing, DecodedModelsAreTheModelsBuiltHere) {
  const Session session = Session::Open(dir_);
  keying::KeySessionOptions options;
  for (int c = 0; c < 3; ++c) {
    SCOPED_TRACE("camera " + std::to_string(c));
    keying::CleanPlateStats stats;
    const keying::CameraModelBuild built = keying::BuildCameraModel(session, c, options, &stats);
    const keying::CameraModelBuild got =
        keying::DecodeCameraModel(session, c, keying::EncodeCameraModel(c, built, stats), "test bytes");
    const keying::KeyerModel& a = built.model;
    const keying::KeyerModel& b = got.model;
    ASSERT_TRUE(b.valid());
    EXPECT_EQ(keying::ToString(a.mode()), keying::ToString(b.mode()));
    EXPECT_EQ(a.options().ToJson(), b.options().ToJson());
    EXPECT_EQ(a.warnings(), b.warnings());
    EXPECT_EQ(a.clean_plate_frames(), b.clean_plate_frames());
    EXPECT_EQ(a.plate_brightness(), b.plate_brightness());
    EXPECT_EQ(built.tuned, got.tuned);
    EXPECT_EQ(built.tuning.Summary(), got.tuning.Summary());
    EXPECT_EQ(built.tuning.notes, got.tuning.notes);
    EXPECT_EQ(built.tuning.measured_threshold, got.tuning.measured_threshold);
    EXPECT_EQ(built.tuning.frame_noise_gain, got.tuning.frame_noise_gain);
    if (a.mode() == keying::KeyerMode::kCombined) {
      const std::size_t px = std::size_t(a.width()) * std::size_t(a.height());
      EXPECT_EQ(0, std::memcmp(a.mean_bgr(), b.mean_bgr(), 3 * px));
      EXPECT_EQ(0, std::memcmp(a.tol_bgr(), b.tol_bgr(), 3 * px));
      EXPECT_EQ(0, std::memcmp(a.inv_sum(), b.inv_sum(), 2 * px));
    }
    for (int f = 0; f < kFrames; ++f) {
      const cv::Mat image = session.ReadFrame(c, f);
      const keying::KeyResult ka = keying::KeyFrame(a, image), kb = keying::KeyFrame(b, image);
      ASSERT_FALSE(ka.mask.empty());
      EXPECT_EQ(0, cv::countNonZero(ka.mask != kb.mask)) << "frame " << f;
      EXPECT_GT(cv::countNonZero(ka.mask), 0) << "frame " << f;  // the figure is keyed at all
    }
  }
  EXPECT_EQ(plates_[1], 8);
}

TEST_F(KeyModelSharing, BadBytesAreASentenceNamingTheSource) {
  const Session session = Session::Open(dir_);
  keying::CleanPlateStats stats;
  const keying::CameraModelBuild built = keying::BuildCameraModel(session, 0, {}, &stats);
  const std::string bytes = keying::EncodeCameraModel(0, built, stats);
  try {
    keying::DecodeCameraModel(session, 0, bytes.substr(0, bytes.size() / 2), "camera 0's model from rank 1");
    FAIL() << "cut bytes decoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera 0's model from rank 1"), std::string::npos) << e.what();
  }
  // Another camera's model is refused, not used.
  EXPECT_THROW(keying::DecodeCameraModel(session, 1, bytes, "test bytes"), InputError);
}

TEST_F(KeyModelSharing, PlanWithSharedModelsEqualsThePlanBuiltHere) {
  const Session session = Session::Open(dir_);
  keying::KeySessionOptions options;
  options.write_masks = false;
  const keying::KeySessionPlan here = keying::PlanKeySession(session, options);
  int provided = 0;
  const keying::KeySessionPlan shared =
      keying::PlanKeySession(session, options, [&](const std::vector<int>& cameras) {
        std::vector<keying::CameraModelBuild> out;
        for (int c : cameras) {
          keying::CleanPlateStats stats;
          const keying::CameraModelBuild b = keying::BuildCameraModel(session, c, options, &stats);
          out.push_back(keying::DecodeCameraModel(session, c, keying::EncodeCameraModel(c, b, stats), "test"));
          ++provided;
        }
        return out;
      });
  EXPECT_EQ(provided, 3);
  EXPECT_EQ(here.warnings, shared.warnings);
  ASSERT_EQ(here.builds.size(), shared.builds.size());
  for (int f = 0; f < kFrames; ++f)
    EXPECT_EQ(keying::KeySessionFrame(session, here, f).ToJson(), keying::KeySessionFrame(session, shared, f).ToJson());
  // A provider returning the wrong number of models is refused.
  EXPECT_THROW(keying::PlanKeySession(session, options, [](const std::vector<int>&) {
                 return std::vector<keying::CameraModelBuild>(1);
               }),
               InputError);
}

TEST(BuildOnceAndShare, AloneBuildsEveryItemInOrder) {
  RunOptions ro;
  ro.mpi = MpiMode::kOff;
  std::vector<int> asked;
  const std::vector<std::string> got = BuildOnceAndShare(
      4,
      [&](const std::vector<int>& items) {
        asked = items;
        std::vector<std::string> out;
        for (int i : items) out.push_back("item " + std::to_string(i));
        return out;
      },
      ro);
  EXPECT_EQ(asked, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(got, (std::vector<std::string>{"item 0", "item 1", "item 2", "item 3"}));
  EXPECT_THROW(BuildOnceAndShare(2, [](const std::vector<int>&) { return std::vector<std::string>(1); }, ro),
               InputError);
  EXPECT_THROW(BuildOnceAndShare(
                   1, [](const std::vector<int>&) -> std::vector<std::string> { throw InputError("no plates"); }, ro),
               InputError);
}

}  // namespace
}  // namespace hullcap::distributed
