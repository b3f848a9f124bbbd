// A small synthetic session keyed end to end: flags for bad frames and cameras, keying.json round
// trip, masks and previews on disk, evaluation against the true silhouettes.
#include "capture/keying/key_frame.h"
#include "capture/keying/key_session.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "tests/keying/synthetic_studio.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

namespace hullcap::keying {
namespace {
namespace fs = std::filesystem;
using testing::RenderSyntheticCleanPlates;
using testing::RenderSyntheticView;
using testing::SyntheticStudioOptions;

std::string Index6(int i) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", i);
  return buf;
}

class KeySessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("hullcap_key_session_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    RingRigOptions ro;
    ro.width = 320;
    ro.height = 240;
    ro.cameras_per_ring = 3;
    ro.ring_heights = {1.2};
    rig_ = MakeRingRig(ro);
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = kFrames;
    SessionWriter w(dir_, info, rig_);
    SyntheticStudioOptions so;
    for (int c = 0; c < 3; ++c) {
      if (c != 2)  // camera 2 has no clean plate
        for (const cv::Mat& p : RenderSyntheticCleanPlates(so, 20, 50 * c)) w.WriteCleanPlate(c, next_plate_[c]++, p);
      for (int f = 0; f < kFrames; ++f) {
        so.figure_x = 0.35 + 0.05 * f;
        so.navy_trousers = c != 2;  // pure chroma keying cannot key navy; not its test here
        so.shadow = c != 2;
        const auto v = RenderSyntheticView(so, 1000 * c + f);
        w.WriteFrame(c, f, v.image);
        w.WriteExtraFile("ground_truth/silhouettes/" + rig_.cameras[c].name + "/" + Index6(f) + ".png", Encode(v.true_mask));
      }
    }
    w.Finish();
    const Session s = Session::Open(dir_);
    // Bad frames: wrong size (cam 0, frame 3), missing (cam 1, frame 4), lens cap (cam 0, frame 5).
    cv::imwrite(s.FramePath(0, 3), cv::Mat(100, 120, CV_8UC3, cv::Scalar(180, 70, 20)));
    fs::remove(s.FramePath(1, 4));
    cv::imwrite(s.FramePath(0, 5), cv::Mat(240, 320, CV_8UC3, cv::Scalar(2, 2, 2)));
    // A damaged header (cam 2, frame 2): the PNG claims 60000 x 60000 pixels.
    std::string png = Encode(cv::Mat(240, 320, CV_8UC3, cv::Scalar(200, 80, 30)));
    for (int k : {16, 20}) {
      const std::uint32_t v = 60000;
      png[std::size_t(k)] = char(v >> 24), png[std::size_t(k) + 1] = char((v >> 16) & 0xff),
      png[std::size_t(k) + 2] = char((v >> 8) & 0xff), png[std::size_t(k) + 3] = char(v & 0xff);
    }
    std::ofstream(s.FramePath(2, 2), std::ios::binary) << png;
  }
  void TearDown() override {
    if (!std::getenv("HULLCAP_KEEP_TEST_SESSION")) fs::remove_all(dir_);
  }
  static std::string Encode(const cv::Mat& m) {
    std::vector<std::uint8_t> buf;
    cv::imencode(".png", m, buf);
    return std::string(buf.begin(), buf.end());
  }
  static constexpr int kFrames = 6;
  std::string dir_;
  Rig rig_;
  int next_plate_[3] = {0, 0, 0};
};

TEST_F(KeySessionTest, KeysFlagsAndEvaluates) {
  const Session session = Session::Open(dir_);
  KeySessionOptions o;
  o.evaluate = true;
  o.preview_every = 2;
  std::vector<std::string> warnings;
  int last_done = 0, calls = 0;
  KeySessionCallbacks cb;
  cb.warning = [&](const std::string& w) { warnings.push_back(w); };
  cb.progress = [&](int done, int total) {
    EXPECT_EQ(total, 3 * kFrames);
    last_done = std::max(last_done, done);
    ++calls;
  };
  const KeySessionResult r = KeySession(session, o, cb);
  EXPECT_EQ(last_done, 3 * kFrames);
  EXPECT_EQ(calls, 3 * kFrames);
  EXPECT_EQ(r.frames_keyed, 3 * kFrames);
  EXPECT_EQ(r.masks_written, 3 * kFrames - 3);  // no mask for the wrong-size, missing and 60000 x 60000 frames
  EXPECT_EQ(r.chroma_only_cameras, 1);
  EXPECT_EQ(r.previews_written, 3 * 3);

  const KeyingReport back = LoadKeyingReport(dir_ + "/silhouettes/keying.json");
  ASSERT_EQ(back.cameras.size(), 3u);
  EXPECT_EQ(back.ToJson(), r.report.ToJson());
  const std::string c0 = rig_.cameras[0].name, c1 = rig_.cameras[1].name, c2 = rig_.cameras[2].name;
  EXPECT_TRUE(back.Flags(c0, 3) & kFlagWrongSize);
  EXPECT_TRUE(back.Flags(c1, 4) & kFlagMissing);
  EXPECT_TRUE(back.Flags(c2, 2) & kFlagWrongSize);
  bool named = false;
  for (const std::string& w : warnings) named |= w.find("60000x60000") != std::string::npos && w.find(c2) != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_TRUE(back.Flags(c0, 5) & kFlagDark);
  EXPECT_TRUE(back.Flags(c0, 5) & kFlagAllForeground);
  EXPECT_TRUE(back.Flags(c2, 1) & kFlagChromaOnly);
  EXPECT_EQ(back.Find(c2)->mode, "chroma_only");
  EXPECT_EQ(back.Find(c0)->mode, "combined");
  EXPECT_TRUE(back.Find(c0)->auto_tuned);
  EXPECT_EQ(back.Find(c0)->clean_plate_frames, 20);
  for (int f : {0, 1, 2, 4}) EXPECT_EQ(back.Flags(c0, f) & kUnusableFlags, 0u) << f;
  EXPECT_EQ(back.Find(c0)->FlaggedFrames(), 2);
  EXPECT_EQ(back.Find(c1)->FlaggedFrames(), 1);
  EXPECT_EQ(back.Find(c2)->FlaggedFrames(), 1);
  EXPECT_EQ(r.flagged, 4);

  // Each problem was reported in a sentence naming the camera and frame.
  const auto said = [&](const std::string& a, const std::string& b) {
    for (const auto& w : warnings)
      if (w.find(a) != std::string::npos && w.find(b) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(said("camera " + c0 + ", frame 3", "120x100"));
  EXPECT_TRUE(said("camera " + c1 + ", frame 4", "missing"));
  EXPECT_TRUE(said("camera " + c0 + ", frame 5", "lens cap"));
  EXPECT_TRUE(said("camera " + c2, "no clean plate"));

  // Files on disk.
  EXPECT_TRUE(fs::exists(dir_ + "/silhouettes/" + c0 + "/000000.png"));
  EXPECT_FALSE(fs::exists(dir_ + "/silhouettes/" + c0 + "/000003.png"));
  EXPECT_FALSE(fs::exists(dir_ + "/silhouettes/" + c1 + "/000004.png"));
  EXPECT_TRUE(fs::exists(dir_ + "/silhouettes/preview/" + c1 + "/000002.jpg"));
  const cv::Mat mask = cv::imread(dir_ + "/silhouettes/" + c1 + "/000001.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(cv::countNonZero(mask == 0) + cv::countNonZero(mask == 255), int(mask.total()));
  std::ifstream opt(dir_ + "/silhouettes/key_options.json");
  const auto j = nlohmann::json::parse(opt);
  EXPECT_TRUE(j.at("evaluate").get<bool>());
  EXPECT_EQ(j.at("preview_every").get<int>(), 2);

  // Against the truth: the good cameras key well; the evaluation counts only frames with masks.
  ASSERT_TRUE(r.evaluated);
  for (const std::string& c : {c0, c1}) {
    const auto* rec = back.Find(c);
    ASSERT_TRUE(rec->has_evaluation);
    EXPECT_GT(rec->evaluation.total.iou(), 0.98) << c;
  }
  EXPECT_EQ(back.Find(c0)->evaluation.frames, kFrames - 2);  // flagged frames are not scored
  EXPECT_EQ(back.Find(c1)->evaluation.frames, kFrames - 1);
  EXPECT_GT(back.Find(c0)->evaluation.min_frame_iou, 0.97);
  EXPECT_GT(back.Find(c2)->evaluation.total.iou(), 0.9);
}

TEST_F(KeySessionTest, UnknownCameraIsAnInputError) {
  const Session session = Session::Open(dir_);
  KeySessionOptions o;
  o.cameras = {"nope"};
  EXPECT_THROW(KeySession(session, o), InputError);
  o.cameras = {};
  o.png_compression = 12;
  try {
    KeySession(session, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("png_compression"), std::string::npos);
  }
}

// A disk too full for the silhouettes: refused before any is written, naming the session folder.
TEST_F(KeySessionTest, RefusesWhenTheDiskCannotHoldTheSilhouettes) {
  const Session session = Session::Open(dir_);
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "1000", 1);
  try {
    KeySession(session, KeySessionOptions{});
    ADD_FAILURE() << "no refusal";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("not enough free disk space for the silhouettes of"), std::string::npos) << m;
    EXPECT_NE(m.find(dir_), std::string::npos) << m;
  }
  ::unsetenv("HULLCAP_FREE_SPACE_BYTES");
  EXPECT_FALSE(fs::exists(fs::path(dir_) / "silhouettes" / "keying.json"));
}

TEST(KeyingReport, RejectsBrokenFilesNamingTheField) {
  EXPECT_THROW(KeyingReport::FromJson("{}", "k.json"), InputError);
  const std::string bad_flag =
      R"({"format":"hullcap-keying/1","first_frame":0,"frame_count":1,"cameras":[{"name":"c","mode":"combined",)"
      R"("frames":[{"frame":0,"flags":["bogus"]}]}]})";
  try {
    KeyingReport::FromJson(bad_flag, "k.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("k.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace hullcap::keying
