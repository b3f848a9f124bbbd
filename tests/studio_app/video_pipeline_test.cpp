// Videos in, review videos out, through the hullcap program as an operator runs it. The simulated
// studio (8 cameras at 320x240, the performer holding the scan pose, the empty studio filmed first)
// is written as one video per camera; `hullcap import-video` makes a session of them, which then
// goes through key -> carve -> scan -> track like any other session.
//  - Lossless FFV1 videos: the session's frames, silhouettes and hull are those of the simulated
//    session keyed and carved directly.
//  - Lossy MPEG-4 videos: the silhouettes stay close to the simulator's true ones.
// Then `hullcap export-video` (grid, per camera, turntable) is decoded: frame count and size, the
// silhouette tint, and the skeleton's colour at the tracked joints (none before tracking).
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "sim/simulate.h"

#include "command_run.h"
#include "icp/tracking_accuracy.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using testing::CommandRun;
using testing::Hullcap;
using testing::RunCommand;
using testing::Slurp;

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

constexpr int kFrames = 2;
constexpr int kPlates = 20;
constexpr double kFps = 30.0;
constexpr int kWidth = 320, kHeight = 240;

fs::path Root() { return fs::temp_directory_path() / ("hullcap_video_pipeline_" + std::to_string(::getpid())); }

// The scratch folder goes when the tests end.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(Root()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

// The simulated scan take with its clean plate and true silhouettes, made once per process.
const fs::path& Original() {
  static const fs::path dir = [] {
    const fs::path d = Root() / "original";
    fs::remove_all(d);
    RingRigOptions ro;
    ro.name = "ring8_320x240";
    ro.cameras_per_ring = 4;
    ro.width = kWidth;
    ro.height = kHeight;
    sim::SimulateOptions so;
    so.out_dir = d.string();
    so.rig = MakeRingRig(ro);
    so.motion = sim::Motion::kScanPose;
    so.performer.height = 1.72;
    so.performer.build = 0.5;
    so.performer.seed = 3;
    so.frame_count = kFrames;
    so.clean_plate_frames = kPlates;
    so.fps = kFps;
    so.truth_voxel_size = 0;
    sim::Simulate(so);
    return d;
  }();
  return dir;
}

// One video per camera, named after it: the empty studio for kPlates frames, then the performer.
void WriteVideos(const fs::path& dir, const std::string& fourcc, const std::string& ext) {
  const Session orig = Session::Open(Original().string());
  fs::create_directories(dir);
  for (int c = 0; c < orig.rig().CameraCount(); ++c) {
    const std::string path = (dir / (orig.rig().cameras[std::size_t(c)].name + ext)).string();
    cv::VideoWriter w(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), kFps,
                      cv::Size(kWidth, kHeight), true);
    ASSERT_TRUE(w.isOpened()) << "cannot write " << fourcc << " to " << path;
    for (int k = 0; k < kPlates; ++k) w.write(orig.ReadCleanPlate(c, k));
    for (int f = 0; f < kFrames; ++f) w.write(orig.ReadFrame(c, f));
  }
}

std::string ImportArgs(const fs::path& videos, const fs::path& session) {
  // The empty studio ends between two frames, as an operator reads it off a player.
  char to[32];
  std::snprintf(to, sizeof to, "%.3f", (kPlates - 0.5) / kFps);
  return "import-video --quiet --rig " + (Original() / "rig.json").string() + " --out " + session.string() +
         " --videos " + videos.string() + " --plate-from 0 --plate-to " + to + " --number-from 0 --kind scan";
}

cv::Mat Silhouette(const fs::path& session, const std::string& camera, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  return cv::imread((session / "silhouettes" / camera / name).string(), cv::IMREAD_GRAYSCALE);
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const cv::Mat fa = a > 127, fb = b > 127;
  const double inter = cv::countNonZero(fa & fb), uni = cv::countNonZero(fa | fb);
  return uni > 0 ? inter / uni : 0;
}

// Pixels of the skeleton's magenta in a decoded (lossy) frame.
cv::Mat SkeletonPixels(const cv::Mat& bgr) {
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  return (ch[0] > 160) & (ch[2] > 160) & (ch[1] < 110);
}

// The skeleton's magenta as VTK shades it (darker on the far side of each bone).
cv::Mat ShadedSkeletonPixels(const cv::Mat& bgr) {
  std::vector<cv::Mat> ch;
  cv::split(bgr, ch);
  cv::Mat g50;
  cv::add(ch[1], cv::Scalar(50), g50);
  return (ch[0] > g50) & (ch[2] > g50);
}

std::vector<cv::Mat> Decode(const fs::path& path, cv::Size* size) {
  cv::VideoCapture cap(path.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> out;
  cv::Mat f;
  while (cap.read(f)) out.push_back(f.clone());
  *size = out.empty() ? cv::Size() : out[0].size();
  return out;
}

// joints.csv: frame -> world joint centres.
TEST(VideoPipeline, ALosslessVideoSessionKeysCarvesScansAndTracksLikeTheDirectSession) {
  const fs::path original = Original(), videos = Root() / "ffv1", session = Root() / "ffv1_session";
  const Session orig = Session::Open(original.string());
  const Rig& rig = orig.rig();
  WriteVideos(videos, "FFV1", ".mkv");

  CommandRun r = Hullcap(ImportArgs(videos, session));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("2 frames (0..1)"), std::string::npos) << r.output;
  const Session made = Session::Open(session.string());
  EXPECT_EQ(made.info().frame_count, kFrames);
  EXPECT_EQ(made.info().kind, SessionKind::kScan);
  EXPECT_EQ(made.rig().CameraCount(), 8);
  EXPECT_TRUE(made.Check({true}).ok()) << made.Check({true}).Summary();
  for (int c = 0; c < rig.CameraCount(); ++c) {
    EXPECT_EQ(made.CleanPlateCount(c), kPlates);
    for (int f = 0; f < kFrames; ++f)
      EXPECT_EQ(cv::norm(made.ReadFrame(c, f), orig.ReadFrame(c, f), cv::NORM_INF), 0) << "camera " << c << " frame " << f;
  }
  EXPECT_TRUE(fs::exists(session / "import_video_options.json"));

  // The same keying and carving of both sessions gives the same silhouettes and hulls.
  for (const fs::path& s : {session, original}) {
    r = Hullcap("key --quiet --no-previews " + s.string());
    ASSERT_EQ(r.code, 0) << r.output;
    r = Hullcap("carve " + s.string() + " --voxel 0.01");
    ASSERT_EQ(r.code, 0) << r.output;
  }
  double worst_iou = 1;
  for (int c = 0; c < rig.CameraCount(); ++c) {
    const std::string cam = rig.cameras[std::size_t(c)].name;
    for (int f = 0; f < kFrames; ++f) {
      const cv::Mat got = Silhouette(session, cam, f), direct = Silhouette(original, cam, f);
      ASSERT_FALSE(got.empty()) << cam;
      ASSERT_FALSE(direct.empty()) << cam;
      EXPECT_EQ(cv::countNonZero(got != direct), 0) << "camera " << cam << " frame " << f;
      worst_iou = std::min(worst_iou, Iou(got, Silhouette(original / "ground_truth", cam, f)));
    }
  }
  const nlohmann::json carved = ReadJson(session / "hulls" / "carve.json"), direct = ReadJson(original / "hulls" / "carve.json");
  const double v_video = carved["frames"][0]["voxels"].get<double>(), v_direct = direct["frames"][0]["voxels"].get<double>();
  std::printf("lossless video session: worst silhouette IoU against the truth %.3f; hull %.0f voxels, direct %.0f\n",
              worst_iou, v_video, v_direct);
  EXPECT_GT(worst_iou, 0.9);
  EXPECT_EQ(v_video, v_direct);

  // Before tracking: a review grid without any skeleton colour, the silhouettes tinted.
  r = Hullcap("export-video --quiet " + session.string() + " --out " + (Root() / "untracked").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("no skeleton drawn"), std::string::npos) << r.output;
  cv::Size size;
  std::vector<cv::Mat> frames = Decode(Root() / "untracked" / "grid.mp4", &size);
  ASSERT_EQ(int(frames.size()), kFrames);
  EXPECT_EQ(size, cv::Size(3 * kWidth, 28 + 3 * kHeight));  // 8 tiles in a 3x3 grid under a header
  for (const cv::Mat& f : frames) EXPECT_LE(cv::countNonZero(SkeletonPixels(f)), 20);
  {
    const cv::Mat tile = frames[0](cv::Rect(0, 28, kWidth, kHeight));
    cv::Mat mask;
    cv::erode(Silhouette(session, rig.cameras[0].name, 0) > 127, mask, cv::Mat(), {-1, -1}, 2);
    ASSERT_GT(cv::countNonZero(mask), 300);
    const double green_tile = cv::mean(tile, mask)[1], green_image = cv::mean(made.ReadFrame(0, 0), mask)[1];
    std::printf("inside the silhouette: green %.1f in the review video, %.1f in the image\n", green_tile, green_image);
    EXPECT_GT(green_tile, green_image + 20);
  }

  r = Hullcap("carve " + session.string() + " --voxel 0.005");
  ASSERT_EQ(r.code, 0) << r.output;
  r = Hullcap("scan " + session.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(ReadJson(session / "template" / "scan_features.json")["status"], "ok") << r.output;
  r = Hullcap("track --quiet " + session.string() + " --template " + (session / "template" / "template.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json tracking = ReadJson(session / "tracking" / "tracking.json");
  EXPECT_EQ(tracking["frames_ok"].get<int>(), kFrames) << tracking.dump();

  // After tracking: the skeleton's colour at the tracked joints of every camera's tile.
  r = Hullcap("export-video --quiet " + session.string());
  ASSERT_EQ(r.code, 0) << r.output;
  frames = Decode(session / "review" / "grid.mp4", &size);
  ASSERT_EQ(int(frames.size()), kFrames);
  const TruthJoints joints = LoadTruthJoints((session / "tracking" / "joints.csv").string());  // same layout
  int checked = 0, found = 0;
  for (int f = 0; f < kFrames; ++f) {
    const cv::Mat sk = SkeletonPixels(frames[std::size_t(f)]);
    for (int c = 0; c < rig.CameraCount(); ++c) {
      const Camera& cam = rig.cameras[std::size_t(c)];
      for (const auto& [name, X] : joints.at(f)) {
        Eigen::Vector2d uv;
        if (!cam.Project(X, &uv) || !cam.InImage(uv)) continue;
        const int x = (c % 3) * kWidth + int(std::lround(uv.x()));
        const int y = 28 + (c / 3) * kHeight + int(std::lround(uv.y()));
        const cv::Rect around = cv::Rect(x - 2, y - 2, 5, 5) & cv::Rect(0, 0, sk.cols, sk.rows);
        ++checked;
        found += cv::countNonZero(sk(around)) > 0;
      }
    }
  }
  std::printf("skeleton colour found at %d of %d projected joints\n", found, checked);
  EXPECT_GT(checked, kFrames * rig.CameraCount() * 15);
  EXPECT_GE(found, checked * 95 / 100);

  // One video per named camera, and a turntable of frame 0 (offscreen VTK).
  r = Hullcap("export-video --quiet " + session.string() + " --camera cam00 --camera cam05 --tile-width 160");
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* cam : {"cam00", "cam05"}) {
    frames = Decode(session / "review" / (std::string(cam) + ".mp4"), &size);
    EXPECT_EQ(int(frames.size()), kFrames) << cam;
    EXPECT_EQ(size, cv::Size(160, 28 + 120)) << cam;
  }
  EXPECT_FALSE(fs::exists(session / "review" / "cam01.mp4"));
  r = Hullcap("export-video --quiet " + session.string() + " --turntable --frame 0 --steps 4 --size 200");
  ASSERT_EQ(r.code, 0) << r.output;
  frames = Decode(session / "review" / "turntable.mp4", &size);
  ASSERT_EQ(int(frames.size()), 4);
  EXPECT_EQ(size, cv::Size(200, 200));
  for (const cv::Mat& f : frames) {
    EXPECT_GT(cv::countNonZero(ShadedSkeletonPixels(f)), 100) << "the skeleton is drawn";
    // The hull is drawn too: grey-blue pixels well away from the white background.
    cv::Mat grey;
    cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey < 215), 1500);
  }
  // Without the skeleton, nothing of its colour (so the pixels counted above are the skeleton's).
  r = Hullcap("export-video --quiet " + session.string() + " --turntable --frame 0 --steps 2 --size 200 --no-skeleton --out " +
              (Root() / "hull_only").string());
  ASSERT_EQ(r.code, 0) << r.output;
  frames = Decode(Root() / "hull_only" / "turntable.mp4", &size);
  ASSERT_EQ(int(frames.size()), 2);
  for (const cv::Mat& f : frames) EXPECT_LT(cv::countNonZero(ShadedSkeletonPixels(f)), 10);

  // Bad options are refused with a sentence.
  r = Hullcap("export-video " + session.string() + " --codec theora");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("codec"), std::string::npos) << r.output;
  r = Hullcap("export-video " + session.string() + " --camera cam99");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("cam99"), std::string::npos) << r.output;
}

TEST(VideoPipeline, ALossyMp4SessionKeysCloseToTheTruth) {
  const fs::path original = Original(), videos = Root() / "mp4v", session = Root() / "mp4v_session";
  const Rig rig = Session::Open(original.string()).rig();
  WriteVideos(videos, "mp4v", ".mp4");
  CommandRun r = Hullcap(ImportArgs(videos, session));
  ASSERT_EQ(r.code, 0) << r.output;
  r = Hullcap("key --quiet --no-previews " + session.string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = Hullcap("carve " + session.string() + " --voxel 0.01");
  ASSERT_EQ(r.code, 0) << r.output;
  // MPEG-4 keeps colour at half resolution (4:2:0), and a keyer keys on colour: at 320x240 the
  // silhouettes gain or lose a rim of about a pixel, which is a large part of a 100-pixel performer
  // (IoU ~0.85) but nothing more: the errors lie within two pixels of the true outline.
  double worst_iou = 1, sum_iou = 0, worst_within = 1;
  int n = 0;
  const cv::Mat ring = cv::getStructuringElement(cv::MORPH_RECT, {5, 5});
  for (int c = 0; c < rig.CameraCount(); ++c)
    for (int f = 0; f < kFrames; ++f) {
      const std::string cam = rig.cameras[std::size_t(c)].name;
      const cv::Mat got = Silhouette(session, cam, f) > 127;
      ASSERT_FALSE(got.empty()) << cam;
      const cv::Mat truth = Silhouette(original / "ground_truth", cam, f) > 127;
      const double iou = Iou(got, truth);
      worst_iou = std::min(worst_iou, iou);
      sum_iou += iou;
      ++n;
      cv::Mat got_grown, truth_grown;
      cv::dilate(got, got_grown, ring);
      cv::dilate(truth, truth_grown, ring);
      const double extra_near = double(cv::countNonZero(got & truth_grown)) / cv::countNonZero(got);
      const double lost_near = double(cv::countNonZero(truth & got_grown)) / cv::countNonZero(truth);
      worst_within = std::min({worst_within, extra_near, lost_near});
    }
  const nlohmann::json carved = ReadJson(session / "hulls" / "carve.json");
  std::printf("mp4v video session: silhouette IoU against the truth mean %.3f, worst %.3f; within two pixels of "
              "the truth: at least %.4f; %d of %d hulls flagged\n",
              sum_iou / n, worst_iou, worst_within, carved["frames_flagged"].get<int>(), kFrames);
  EXPECT_GT(sum_iou / n, 0.8);
  EXPECT_GT(worst_iou, 0.75);
  EXPECT_GT(worst_within, 0.98);
  EXPECT_EQ(carved["frames_flagged"].get<int>(), 0);
}

TEST(VideoPipeline, ACutVideosMissingFramesAreFlaggedByKeyCarveAndTheReviewVideo) {
  const fs::path videos = Root() / "cut", session = Root() / "cut_session";
  WriteVideos(videos, "FFV1", ".mkv");
  // cam07's copy stopped part-way: the take's frames (the file's last) are gone.
  const fs::path cut = videos / "cam07.mkv";
  fs::resize_file(cut, fs::file_size(cut) * 60 / 100);
  // Mistakes on the command line exit 2 with a sentence, before anything is written.
  CommandRun r = Hullcap(ImportArgs(videos, session) + " --offset cam99=1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("cam99"), std::string::npos) << r.output;
  r = Hullcap(ImportArgs(videos, session) + " --frames 30:25");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(session / "session.json"));

  r = Hullcap(ImportArgs(videos, session));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("flagged: camera cam07"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cam07.mkv"), std::string::npos) << r.output;
  const Session made = Session::Open(session.string());
  const SessionCheck check = made.Check();
  ASSERT_EQ(int(check.issues.size()), kFrames) << check.Summary();
  for (const FrameIssue& i : check.issues) EXPECT_EQ(i.camera, "cam07");

  r = Hullcap("key --quiet --no-previews " + session.string());
  ASSERT_EQ(r.code, 0) << r.output;
  r = Hullcap("carve " + session.string() + " --voxel 0.01");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json carved = ReadJson(session / "hulls" / "carve.json");
  for (const nlohmann::json& f : carved["frames"]) {
    EXPECT_TRUE(f["flagged"].get<bool>()) << f.dump();
    EXPECT_NE(f["unknown_cameras"].dump().find("cam07"), std::string::npos) << f.dump();
    EXPECT_EQ(f["cameras_used"].get<int>(), 7) << f.dump();
  }

  // The review grid says which camera has no image, and frames the flagged frames in red.
  r = Hullcap("export-video " + session.string() + " --codec mjpg");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(std::to_string(kFrames) + " flagged"), std::string::npos) << r.output;
  cv::Size size;
  const std::vector<cv::Mat> frames = Decode(session / "review" / "grid.avi", &size);
  ASSERT_EQ(int(frames.size()), kFrames);
  for (const cv::Mat& f : frames) {
    const cv::Vec3b edge = f.at<cv::Vec3b>(size.height / 2, 1);
    EXPECT_GT(edge[2], 180) << "a red frame round a flagged frame";
    EXPECT_LT(edge[1], 100);
    // cam07's tile (third row, second column) is the grey "no image" tile.
    const cv::Scalar tile = cv::mean(f(cv::Rect(kWidth + 20, 28 + 2 * kHeight + 20, kWidth - 40, kHeight / 3)));
    EXPECT_NEAR(tile[0], 60, 12);
    EXPECT_NEAR(tile[1], 60, 12);
    EXPECT_NEAR(tile[2], 60, 12);
  }
}

}  // namespace
}  // namespace hullcap
