#include "studio_app/distributed/session_digest_stage.h"

#include "common/atomic_file.h"
#include "rigs/ring_rig.h"
#include "studio_app/distributed/frame_runner.h"
#include "tests/distributed/test_dirs.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <filesystem>

namespace hullcap::distributed {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// The same pixels written with two PNG compression levels.
void Write(const std::string& dir, int compression) {
  RingRigOptions ro;
  ro.width = 40;
  ro.height = 30;
  ro.ring_heights = {1.0};
  ro.cameras_per_ring = 2;
  SessionInfo info;
  info.frame_count = 4;
  SessionWriterOptions wo;
  wo.png_compression = compression;
  SessionWriter w(dir, info, MakeRingRig(ro), wo);
  for (int f = 0; f < 4; ++f)
    for (int c = 0; c < 2; ++c) {
      cv::Mat img(30, 40, CV_8UC3);
      for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) img.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x * y + f), uchar(c * 90), uchar(y * 8));
      w.WriteFrame(c, f, img);
    }
  w.Finish();
}

RunSummary Digest(const std::string& dir) {
  auto s = std::make_shared<const Session>(Session::Open(dir));
  RunOptions ro;
  ro.mpi = MpiMode::kOff;
  ro.progress_seconds = 0;
  return RunFrames(MakeDigestTask(s), SessionFrames(*s), ro);
}

TEST(SessionDigestStageTest, DigestsPixelsNotFileBytesAndFlagsBadFrames) {
  ScratchDir a("digest_a"), b("digest_b");
  Write(a.path(), 1);
  Write(b.path(), 9);
  ASSERT_NE(testing::Slurp(a / "frames/cam00/000002.png"), testing::Slurp(b / "frames/cam00/000002.png"));
  Digest(a.path());
  Digest(b.path());
  const auto ja = nlohmann::json::parse(testing::Slurp(a / "digest/digest.json"));
  const auto jb = nlohmann::json::parse(testing::Slurp(b / "digest/digest.json"));
  EXPECT_EQ(ja.at("frames"), jb.at("frames"));
  ASSERT_EQ(ja.at("frames").size(), 4u);
  // Different frames, different digests.
  EXPECT_NE(ja["frames"][1]["cameras"][0]["pixels"], ja["frames"][2]["cameras"][0]["pixels"]);

  // A truncated image: the frame is flagged, the camera named, the others still digested.
  const std::string png = testing::Slurp(b / "frames/cam01/000002.png");
  WriteFileAtomically(b / "frames/cam01/000002.png", png.substr(0, png.size() / 2));
  const RunSummary r = Digest(b.path());
  EXPECT_EQ(r.tasks[0].computed, 1);  // only the frame whose input changed
  EXPECT_EQ(r.tasks[0].flagged, 1);
  const auto jc = nlohmann::json::parse(testing::Slurp(b / "digest/digest.json"));
  ASSERT_EQ(jc.at("flagged").size(), 1u);
  EXPECT_EQ(jc["flagged"][0]["frame"], 2);
  EXPECT_NE(jc["flagged"][0]["problem"].get<std::string>().find("cam01"), std::string::npos) << jc["flagged"][0];
  EXPECT_EQ(jc["frames"][2]["cameras"][0], ja["frames"][2]["cameras"][0]);
  EXPECT_EQ(jc["frames"][2]["cameras"][1]["status"], "bad");
}

}  // namespace
}  // namespace hullcap::distributed
