#include "common/image_file.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "session/session.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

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

// A clean-plate session as `hullcap record --kind clean_plate` and `record to-session` write it: the
// empty studio in frames/, no clean_plate/ folder. Its frames are what a keyer reads as its plates;
// a performance session's frames are not, and a clean_plate/ folder of its own comes first.
TEST_F(SessionTest, ACleanPlateSessionsFramesAreItsPlates) {
  info.kind = SessionKind::kCleanPlate;
  {
    SessionWriter w(dir, info, rig);
    for (int c = 0; c < rig.CameraCount(); ++c)
      for (int f = 10; f < 14; ++f) w.WriteFrame(c, f, cv::Mat(48, 64, CV_8UC3, cv::Scalar(c, f, 7)));
    w.Finish();
  }
  const Session s = Session::Open(dir);
  for (int c = 0; c < rig.CameraCount(); ++c) EXPECT_EQ(s.CleanPlateCount(c), 4) << "camera " << c;
  const cv::Mat plate = s.ReadCleanPlate(2, 1);
  ASSERT_FALSE(plate.empty());
  EXPECT_EQ(plate.at<cv::Vec3b>(3, 3), cv::Vec3b(2, 11, 7));  // plate 1 = frame first_frame + 1
  EXPECT_EQ(s.Check().clean_plate_counts, (std::vector<int>{4, 4, 4}));

  // The same files in a performance session are frames, not plates.
  info.kind = SessionKind::kPerformance;
  fs::remove_all(dir);
  {
    SessionWriter w(dir, info, rig);
    for (int c = 0; c < rig.CameraCount(); ++c)
      for (int f = 10; f < 14; ++f) w.WriteFrame(c, f, cv::Mat(48, 64, CV_8UC3, cv::Scalar(c, f, 7)));
    w.Finish();
  }
  EXPECT_EQ(Session::Open(dir).CleanPlateCount(0), 0);

  // A clean-plate session with a clean_plate/ folder reads that one.
  info.kind = SessionKind::kCleanPlate;
  fs::remove_all(dir);
  WriteAll();
  const Session both = Session::Open(dir);
  EXPECT_EQ(both.CleanPlateCount(1), 3);
  EXPECT_EQ(both.ReadCleanPlate(1, 0).at<cv::Vec3b>(0, 0), cv::Vec3b(255, 0, 0));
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

// A header claiming 60000 x 60000 pixels is refused before anything is decoded.
TEST_F(SessionTest, HugeHeaderIsAWrongSizeFrame) {
  WriteAll();
  const fs::path p = fs::path(dir) / "frames" / "cam01" / "000011.png";
  std::string png;
  {
    std::ifstream in(p, std::ios::binary);
    png.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (int k : {16, 20}) png[std::size_t(k)] = 0, png[std::size_t(k) + 1] = 0, png[std::size_t(k) + 2] = char(0xea),
                          png[std::size_t(k) + 3] = char(0x60);  // 60000
  std::ofstream(p, std::ios::binary | std::ios::trunc) << png;
  int w = 0, h = 0;
  ASSERT_TRUE(ImageHeaderSize(p.string(), &w, &h));
  EXPECT_EQ(w, 60000);
  EXPECT_EQ(h, 60000);
  std::string err;
  EXPECT_TRUE(Session::Open(dir).ReadFrame(1, 11, &err).empty());
  EXPECT_NE(err.find("wrong size 60000x60000"), std::string::npos) << err;
  EXPECT_NE(err.find("cam01"), std::string::npos) << err;
}

// A frame count the files cannot meet is cut to the frames there are and said; memory and work
// never follow the claim.
TEST_F(SessionTest, ClaimedFrameCountBeyondTheFilesIsCut) {
  WriteAll();
  const std::string json_path = (fs::path(dir) / "session.json").string();
  std::string text;
  {
    std::ifstream in(json_path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t at = text.find("\"frame_count\"");
  ASSERT_NE(at, std::string::npos);
  const std::size_t colon = text.find(':', at), end = text.find_first_of(",}", colon);
  text = text.substr(0, colon + 1) + "2000000000" + text.substr(end);
  std::ofstream(json_path, std::ios::trunc) << text;
  const Session s = Session::Open(dir);
  EXPECT_EQ(s.info().frame_count, 4);
  EXPECT_EQ(s.end_frame(), 14);
  ASSERT_EQ(s.notes().size(), 1u);
  EXPECT_NE(s.notes()[0].find("2000000000"), std::string::npos) << s.notes()[0];
  EXPECT_NE(s.notes()[0].find("session.json"), std::string::npos) << s.notes()[0];
  // A gap at the end of one camera only is not a cut: another camera has the frame.
  fs::remove(fs::path(dir) / "frames" / "cam00" / "000013.png");
  EXPECT_EQ(Session::Open(dir).info().frame_count, 4);
}

TEST(ImageFile, HeaderSizesOfPngAndJpeg) {
  const std::string base = (fs::temp_directory_path() / ("hullcap_image_file_" + std::to_string(::getpid()))).string();
  const cv::Mat img(37, 53, CV_8UC3, cv::Scalar(10, 20, 30));
  for (const char* ext : {".png", ".jpg"}) {
    std::vector<std::uint8_t> buf;
    ASSERT_TRUE(cv::imencode(ext, img, buf));
    const std::string path = base + ext;
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(buf.data()), std::streamsize(buf.size()));
    int w = 0, h = 0;
    ASSERT_TRUE(ImageHeaderSize(path, &w, &h)) << ext;
    EXPECT_EQ(w, 53) << ext;
    EXPECT_EQ(h, 37) << ext;
    EXPECT_TRUE(ReadImageFile(path, cv::IMREAD_COLOR, 53, 37).ok()) << ext;
    EXPECT_EQ(ReadImageFile(path, cv::IMREAD_COLOR, 64, 48).status, ImageReadStatus::kWrongSize) << ext;
    fs::remove(path);
  }
  EXPECT_EQ(ReadImageFile(base + ".missing.png", cv::IMREAD_COLOR, 0, 0).status, ImageReadStatus::kMissing);
  std::ofstream(base + ".txt") << "not an image";
  int w = 0, h = 0;
  EXPECT_FALSE(ImageHeaderSize(base + ".txt", &w, &h));
  EXPECT_EQ(ReadImageFile(base + ".txt", cv::IMREAD_COLOR, 0, 0).status, ImageReadStatus::kUnreadable);
  fs::remove(base + ".txt");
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
