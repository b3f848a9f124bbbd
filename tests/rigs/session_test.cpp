#include "rigs/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/session.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>

namespace hullcap {
namespace fs = std::filesystem;
namespace {

class SessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = (fs::temp_directory_path() / ("hullcap_session_" + std::to_string(::getpid()))).string();
    fs::remove_all(dir);
    RingRigOptions o;
    o.width = 64;
    o.height = 48;
    o.ring_heights = {1.0};
    o.cameras_per_ring = 3;
    rig = MakeRingRig(o);
    info.kind = SessionKind::kPerformance;
    info.frame_count = 4;
    info.first_frame = 10;
    info.extra_json = R"({"performer":"sim"})";
  }
  void TearDown() override { fs::remove_all(dir); }
  void WriteAll() {
    SessionWriter w(dir, info, rig);
    for (int c = 0; c < rig.CameraCount(); ++c) {
      for (int f = 10; f < 14; ++f) w.WriteFrame(c, f, cv::Mat(48, 64, CV_8UC3, cv::Scalar(c, f, 200)));
      for (int k = 0; k < 3; ++k) w.WriteCleanPlate(c, k, cv::Mat(48, 64, CV_8UC3, cv::Scalar(255, 0, 0)));
    }
    w.Finish();
  }
  std::string dir;
  Rig rig;
  SessionInfo info;
};

TEST_F(SessionTest, WriteThenReadBack) {
  WriteAll();
  const Session s = Session::Open(dir);
  EXPECT_EQ(s.info().frame_count, 4);
  EXPECT_EQ(s.first_frame(), 10);
  EXPECT_EQ(s.rig().CameraCount(), 3);
  EXPECT_NE(s.info().extra_json.find("performer"), std::string::npos);
  const SessionCheck check = s.Check({true});
  EXPECT_TRUE(check.ok()) << check.Summary();
  EXPECT_EQ(check.frames_present, 12);
  EXPECT_EQ(check.clean_plate_counts, (std::vector<int>{3, 3, 3}));
  const cv::Mat img = s.ReadFrame(1, 12);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.at<cv::Vec3b>(5, 5), cv::Vec3b(1, 12, 200));  // lossless, BGR in memory
  EXPECT_TRUE(fs::exists(fs::path(dir) / "frames" / "cam01" / "000012.png"));
}

TEST_F(SessionTest, MissingFrameIsAFlaggedGap) {
  WriteAll();
  fs::remove(fs::path(dir) / "frames" / "cam02" / "000011.png");
  const Session s = Session::Open(dir);
  const SessionCheck check = s.Check();
  ASSERT_EQ(check.issues.size(), 1u);
  EXPECT_EQ(check.issues[0].camera, "cam02");
  EXPECT_EQ(check.issues[0].index, 11);
  EXPECT_EQ(check.issues[0].problem, "missing");
  EXPECT_EQ(check.frames_present, 11);
  std::string err;
  EXPECT_TRUE(s.ReadFrame(2, 11, &err).empty());
  EXPECT_NE(err.find("cam02"), std::string::npos);
  EXPECT_NE(err.find("frame 11"), std::string::npos);
}

TEST_F(SessionTest, TruncatedFrameIsReported) {
  WriteAll();
  const fs::path p = fs::path(dir) / "frames" / "cam00" / "000013.png";
  fs::resize_file(p, 40);
  const Session s = Session::Open(dir);
  const SessionCheck check = s.Check({true});
  ASSERT_EQ(check.issues.size(), 1u);
  EXPECT_NE(check.issues[0].problem.find("unreadable"), std::string::npos) << check.issues[0].problem;
}

TEST_F(SessionTest, WrongSizeFrameIsReported) {
  WriteAll();
  {
    SessionWriter w(dir + "_tmp", info, rig);
    w.WriteFrame(0, 10, cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)));
    fs::copy_file(fs::path(dir + "_tmp") / "frames" / "cam00" / "000010.png",
                  fs::path(dir) / "frames" / "cam00" / "000010.png", fs::copy_options::overwrite_existing);
    fs::remove_all(dir + "_tmp");
  }
  std::string err;
  EXPECT_TRUE(Session::Open(dir).ReadFrame(0, 10, &err).empty());
  EXPECT_NE(err.find("wrong size 10x10"), std::string::npos) << err;
}

TEST_F(SessionTest, BrokenSessionJsonNamesField) {
  WriteAll();
  std::ofstream(fs::path(dir) / "session.json") << R"({"format":"hullcap-session/1","kind":"dance"})";
  try {
    Session::Open(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'kind'"), std::string::npos) << e.what();
  }
}

TEST_F(SessionTest, SessionJsonHasTheDocumentedKeys) {
  const std::string text = SessionInfoToJson(info);
  const std::size_t f = text.find("\"format\""), k = text.find("\"kind\""), r = text.find("\"rig\"");
  ASSERT_NE(f, std::string::npos);
  EXPECT_LT(f, k);
  EXPECT_LT(k, r);
  const SessionInfo back = ParseSessionInfo(text, "x");
  EXPECT_EQ(back.frame_count, info.frame_count);
  EXPECT_EQ(back.first_frame, info.first_frame);
  EXPECT_EQ(back.image_format, "png");
}

TEST_F(SessionTest, MissingFolderIsAClearError) {
  try {
    Session::Open(dir + "/nope");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}

}  // namespace
}  // namespace hullcap
