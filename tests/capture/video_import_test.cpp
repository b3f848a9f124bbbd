// Video files into sessions (capture/video_import.h): videos written here with cv::VideoWriter from
// the simulated studio's frames (4 cameras at 160x120), imported, and the session compared with the
// frames that went in. FFV1 in Matroska is lossless, so frames must come back bit-exact; MPEG-4 in
// MP4 is the lossy path (a PSNR bound). Offsets, a cut file, a wrong size, an unreadable file, a
// clean plate too short for the keyer, a flash and a full disk.
#include "capture/video_import.h"

#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "sim/simulate.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <unistd.h>

namespace hullcap::capture {
namespace {
namespace fs = std::filesystem;

constexpr int kFrames = 8;
constexpr int kPlates = 20;
constexpr double kFps = 30.0;

fs::path Root() { return fs::temp_directory_path() / ("hullcap_video_import_" + std::to_string(::getpid())); }

// The scratch folder goes when the tests end.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(Root()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

fs::path Scratch(const std::string& name) {
  const fs::path p = Root() / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

Rig SmallRig() {
  RingRigOptions ro;
  ro.name = "ring4_160x120";
  ro.cameras_per_ring = 2;
  ro.width = 160;
  ro.height = 120;
  return MakeRingRig(ro);
}

// The simulated studio's frames and clean plates, per camera (BGR), rendered once per process.
struct Source {
  Rig rig;
  std::vector<std::vector<cv::Mat>> frames;  // [camera][frame]
  std::vector<std::vector<cv::Mat>> plates;  // [camera][k]
};
const Source& Sim() {
  static const Source s = [] {
    Source out;
    out.rig = SmallRig();
    sim::SimulateOptions so;
    so.out_dir = (Root() / "sim").string();
    fs::remove_all(so.out_dir);
    so.rig = out.rig;
    so.frame_count = kFrames;
    so.clean_plate_frames = kPlates;
    so.fps = kFps;
    so.truth_voxel_size = 0;
    so.write_true_silhouettes = false;
    sim::Simulate(so);
    const Session session = Session::Open(so.out_dir);
    for (int c = 0; c < out.rig.CameraCount(); ++c) {
      out.frames.emplace_back();
      out.plates.emplace_back();
      for (int f = 0; f < kFrames; ++f) out.frames.back().push_back(session.ReadFrame(c, f));
      for (int k = 0; k < kPlates; ++k) out.plates.back().push_back(session.ReadCleanPlate(c, k));
    }
    return out;
  }();
  return s;
}

void WriteVideo(const fs::path& path, const std::string& fourcc, const std::vector<cv::Mat>& frames, double fps = kFps) {
  ASSERT_FALSE(frames.empty());
  cv::VideoWriter w(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]),
                    fps, frames[0].size(), true);
  ASSERT_TRUE(w.isOpened()) << "cannot write " << fourcc << " to " << path;
  for (const cv::Mat& f : frames) w.write(f);
}

// One video per camera in `dir`, named after the camera: plates (optional) then frames.
void WriteCameraVideos(const fs::path& dir, const std::string& fourcc, const std::string& ext, bool with_plates) {
  const Source& s = Sim();
  fs::create_directories(dir);
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    std::vector<cv::Mat> v;
    if (with_plates) v = s.plates[std::size_t(c)];
    v.insert(v.end(), s.frames[std::size_t(c)].begin(), s.frames[std::size_t(c)].end());
    WriteVideo(dir / (s.rig.cameras[std::size_t(c)].name + ext), fourcc, v);
  }
}

void WritePlateVideos(const fs::path& dir, int count = kPlates) {
  const Source& s = Sim();
  fs::create_directories(dir);
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    std::vector<cv::Mat> v(s.plates[std::size_t(c)].begin(), s.plates[std::size_t(c)].begin() + count);
    WriteVideo(dir / (s.rig.cameras[std::size_t(c)].name + ".mkv"), "FFV1", v);
  }
}

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  return !a.empty() && a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

std::string ErrorOf(const Rig& rig, const VideoImportOptions& o) {
  try {
    ImportVideos(rig, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

nlohmann::json SessionJson(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "session.json");
  std::stringstream ss;
  ss << in.rdbuf();
  return nlohmann::json::parse(ss.str());
}

TEST(VideoImport, LosslessVideosGiveTheSourceFramesAndPlatesExactly) {
  const Source& s = Sim();
  const fs::path dir = Scratch("lossless");
  WriteCameraVideos(dir / "videos", "FFV1", ".mkv", false);
  WritePlateVideos(dir / "plates");
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  o.plate_videos_dir = (dir / "plates").string();
  const VideoImportResult r = ImportVideos(s.rig, o);
  EXPECT_EQ(r.frame_count, kFrames) << r.Summary();
  EXPECT_EQ(r.frames_written, kFrames * s.rig.CameraCount());
  EXPECT_EQ(r.frames_flagged, 0);
  EXPECT_DOUBLE_EQ(r.fps, kFps);

  const Session session = Session::Open(o.out_dir);
  EXPECT_TRUE(session.Check({true}).ok()) << session.Check({true}).Summary();
  EXPECT_EQ(session.info().frame_count, kFrames);
  EXPECT_EQ(session.first_frame(), 0);
  EXPECT_DOUBLE_EQ(session.info().fps, kFps);
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    EXPECT_EQ(session.CleanPlateCount(c), kPlates);
    for (int f = 0; f < kFrames; ++f)
      EXPECT_TRUE(Equal(session.ReadFrame(c, f), s.frames[std::size_t(c)][std::size_t(f)])) << "camera " << c << " frame " << f;
    for (int k = 0; k < kPlates; ++k)
      EXPECT_TRUE(Equal(session.ReadCleanPlate(c, k), s.plates[std::size_t(c)][std::size_t(k)])) << "plate " << k;
  }
  const nlohmann::json video = SessionJson(o.out_dir)["video"];
  EXPECT_EQ(video["cameras"].size(), std::size_t(s.rig.CameraCount()));
  EXPECT_EQ(video["cameras"][0]["codec"], "FFV1");
  EXPECT_EQ(video["clean_plate"]["source"], "videos");
  EXPECT_TRUE(video["missing"].empty());
}

TEST(VideoImport, LossyMp4WithItsOwnCleanPlateIsCloseToTheSource) {
  const Source& s = Sim();
  const fs::path dir = Scratch("lossy");
  // The empty studio first (20 frames), then the take: the realistic way to film it.
  WriteCameraVideos(dir / "videos", "mp4v", ".mp4", true);
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  o.plate_from_s = 0;
  o.plate_to_s = kPlates / kFps;
  o.number_from = 0;
  int progress_calls = 0;
  o.progress = [&](int done, int total) {
    ++progress_calls;
    EXPECT_LE(done, total);
  };
  const VideoImportResult r = ImportVideos(s.rig, o);
  EXPECT_EQ(r.first_video_frame, kPlates);  // the take starts after the clean plate
  EXPECT_EQ(r.frame_count, kFrames) << r.Summary();
  EXPECT_EQ(r.frames_flagged, 0);
  EXPECT_GE(progress_calls, kFrames);
  const Session session = Session::Open(o.out_dir);
  double worst = 1e9;
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    ASSERT_EQ(session.CleanPlateCount(c), kPlates);
    for (int f = 0; f < kFrames; ++f) {
      const cv::Mat got = session.ReadFrame(c, f);
      ASSERT_FALSE(got.empty());
      worst = std::min(worst, cv::PSNR(got, s.frames[std::size_t(c)][std::size_t(f)]));
    }
    worst = std::min(worst, cv::PSNR(session.ReadCleanPlate(c, 0), s.plates[std::size_t(c)][0]));
  }
  std::printf("mp4v at 160x120: worst frame PSNR %.1f dB\n", worst);
  EXPECT_GT(worst, 28.0);
  EXPECT_LT(worst, 99.0);  // lossy indeed: the test would not notice a swapped frame otherwise
}

TEST(VideoImport, OffsetsShiftEachCamerasFrames) {
  const Source& s = Sim();
  const fs::path dir = Scratch("offset");
  fs::create_directories(dir / "videos");
  // Explicit files in rig order (not named after the cameras). Camera 1's video has two junk
  // frames first; camera 2's started one frame late.
  std::vector<std::string> files;
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    std::vector<cv::Mat> v = s.frames[std::size_t(c)];
    if (c == 1) {
      v.insert(v.begin(), cv::Mat(v[0].size(), CV_8UC3, cv::Scalar(0, 0, 0)));
      v.insert(v.begin(), cv::Mat(v[0].size(), CV_8UC3, cv::Scalar(255, 255, 255)));
    }
    if (c == 2) v.erase(v.begin());
    files.push_back((dir / "videos" / ("take_" + std::to_string(c) + ".mkv")).string());
    WriteVideo(files.back(), "FFV1", v);
  }
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos = files;
  const std::string cam1 = s.rig.cameras[1].name, cam2 = s.rig.cameras[2].name;
  ParseVideoOffset(cam1 + "=2", &o.offsets, "--offset");
  ParseVideoOffset(cam2 + "=-1", &o.offsets, "--offset");
  const VideoImportResult r = ImportVideos(s.rig, o);
  EXPECT_EQ(r.cameras[1].offset, 2);
  EXPECT_EQ(r.cameras[2].offset, -1);
  EXPECT_EQ(r.frame_count, kFrames);
  const Session session = Session::Open(o.out_dir);
  for (int c = 0; c < s.rig.CameraCount(); ++c)
    for (int f = 0; f < kFrames; ++f) {
      const cv::Mat got = session.ReadFrame(c, f);
      if (c == 2 && f == 0) {
        EXPECT_TRUE(got.empty()) << "camera 2 has no frame 0: its video started a frame late";
        continue;
      }
      EXPECT_TRUE(Equal(got, s.frames[std::size_t(c)][std::size_t(f)])) << "camera " << c << " frame " << f;
    }
  EXPECT_EQ(r.cameras[2].frames_flagged, 1);
  EXPECT_EQ(r.frames_flagged, 1);
  const SessionCheck check = session.Check();
  ASSERT_EQ(check.issues.size(), 1u) << check.Summary();
  EXPECT_EQ(check.issues[0].camera, cam2);
  EXPECT_EQ(check.issues[0].index, 0);

  // Without the offset, camera 1's first frames are the junk: the offset is what lines them up.
  VideoImportOptions plain = o;
  plain.offsets.clear();
  plain.out_dir = (dir / "plain").string();
  ImportVideos(s.rig, plain);
  EXPECT_FALSE(Equal(Session::Open(plain.out_dir).ReadFrame(1, 0), s.frames[1][0]));

  // A --frames range counts video frames (before the offsets); --offset naming no camera is refused.
  VideoImportOptions ranged = o;
  ranged.out_dir = (dir / "ranged").string();
  ranged.frames = ParseVideoFrameRange("3:7", "--frames");
  const VideoImportResult rr = ImportVideos(s.rig, ranged);
  EXPECT_EQ(rr.first_frame, 3);
  EXPECT_EQ(rr.frame_count, 4);
  EXPECT_TRUE(Equal(Session::Open(ranged.out_dir).ReadFrame(1, 3), s.frames[1][3]));
  VideoImportOptions bad = o;
  bad.out_dir = (dir / "bad").string();
  bad.offsets["cam99"] = 1;
  EXPECT_NE(ErrorOf(s.rig, bad).find("cam99"), std::string::npos);
}

TEST(VideoImport, ACutVideoIsNamedAndItsMissingFramesFlagged) {
  const Source& s = Sim();
  const fs::path dir = Scratch("cut");
  WriteCameraVideos(dir / "videos", "FFV1", ".mkv", false);
  const std::string cam3 = s.rig.cameras[3].name;
  const fs::path cut = dir / "videos" / (cam3 + ".mkv");
  fs::resize_file(cut, fs::file_size(cut) * 55 / 100);
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  const VideoImportResult r = ImportVideos(s.rig, o);  // goes on
  EXPECT_EQ(r.frame_count, kFrames) << "the other cameras' frames are all there";
  const VideoCameraImport& c3 = r.cameras[3];
  EXPECT_GE(c3.frames_flagged, 2) << "a cut at 55 % loses frames";
  EXPECT_LT(c3.frames_flagged, kFrames);
  EXPECT_EQ(c3.frames_written + c3.frames_flagged, kFrames);
  ASSERT_FALSE(c3.problems.empty());
  EXPECT_NE(c3.problems[0].find(cut.filename().string()), std::string::npos) << c3.problems[0];
  EXPECT_NE(c3.problems[0].find("cut or damaged"), std::string::npos) << c3.problems[0];
  for (int c = 0; c < 3; ++c) EXPECT_EQ(r.cameras[std::size_t(c)].frames_flagged, 0);

  // Every frame that is there is the source frame (no half-decoded frame kept); the rest are flagged
  // gaps that Session::Check names and session.json explains.
  const Session session = Session::Open(o.out_dir);
  int present = 0;
  for (int f = 0; f < kFrames; ++f) {
    const cv::Mat got = session.ReadFrame(3, f);
    if (got.empty()) continue;
    ++present;
    EXPECT_TRUE(Equal(got, s.frames[3][std::size_t(f)])) << "frame " << f;
    EXPECT_EQ(present, f + 1) << "frames are missing only at the end";
  }
  EXPECT_EQ(present, c3.frames_written);
  const SessionCheck check = session.Check();
  EXPECT_EQ(int(check.issues.size()), c3.frames_flagged);
  for (const FrameIssue& i : check.issues) EXPECT_EQ(i.camera, cam3);
  const nlohmann::json missing = SessionJson(o.out_dir)["video"]["missing"];
  ASSERT_FALSE(missing.empty());
  EXPECT_EQ(missing[0]["camera"], cam3);
  EXPECT_NE(missing.dump().find(cut.filename().string()), std::string::npos);
}

TEST(VideoImport, AWrongSizeIsRefusedNamingCameraSizesAndFile) {
  const Source& s = Sim();
  const fs::path dir = Scratch("size");
  WriteCameraVideos(dir / "videos", "FFV1", ".mkv", false);
  const std::string cam2 = s.rig.cameras[2].name;
  std::vector<cv::Mat> big(3, cv::Mat(150, 200, CV_8UC3, cv::Scalar(200, 100, 50)));
  WriteVideo(dir / "videos" / (cam2 + ".mkv"), "FFV1", big);
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  const std::string e = ErrorOf(s.rig, o);
  EXPECT_NE(e.find("camera " + cam2), std::string::npos) << e;
  EXPECT_NE(e.find("200x150"), std::string::npos) << e;
  EXPECT_NE(e.find("160x120"), std::string::npos) << e;
  EXPECT_NE(e.find(cam2 + ".mkv"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(o.out_dir + "/session.json")) << "refused before writing";
}

// The camera's frames, all flagged; the import goes on with the others.
void ExpectCameraUnreadable(const VideoImportResult& r, const std::string& dir, int camera, const fs::path& file) {
  const VideoCameraImport& ci = r.cameras[std::size_t(camera)];
  EXPECT_EQ(r.frame_count, kFrames) << r.Summary();
  EXPECT_EQ(ci.frames_written, 0);
  EXPECT_EQ(ci.frames_flagged, kFrames);
  EXPECT_EQ(r.frames_written, kFrames * (int(r.cameras.size()) - 1));
  ASSERT_FALSE(ci.problems.empty());
  EXPECT_NE(ci.problems[0].find("camera " + ci.camera), std::string::npos) << ci.problems[0];
  EXPECT_NE(ci.problems[0].find(file.string()), std::string::npos) << ci.problems[0];
  EXPECT_NE(ci.problems[0].find("cannot be opened"), std::string::npos) << ci.problems[0];
  const SessionCheck check = Session::Open(dir).Check();
  EXPECT_EQ(int(check.issues.size()), kFrames) << check.Summary();
  for (const FrameIssue& i : check.issues) EXPECT_EQ(i.camera, ci.camera);
  const nlohmann::json missing = SessionJson(dir)["video"]["missing"];
  ASSERT_EQ(missing.size(), 1u) << missing.dump();
  EXPECT_EQ(missing[0]["frames"], nlohmann::json::array({0, kFrames - 1}));
}

TEST(VideoImport, AVideoThatCannotBeOpenedIsNamedAndItsCameraFlagged) {
  const Source& s = Sim();
  const fs::path dir = Scratch("unreadable");
  WriteCameraVideos(dir / "videos", "mp4v", ".mp4", false);
  const std::string cam1 = s.rig.cameras[1].name;
  // An MP4 cut before its end has lost its index (the moov atom is written last).
  const fs::path cut = dir / "videos" / (cam1 + ".mp4");
  fs::resize_file(cut, fs::file_size(cut) / 2);
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  ExpectCameraUnreadable(ImportVideos(s.rig, o), o.out_dir, 1, cut);
  // Not a video at all.
  { std::ofstream(cut) << "this is not a video\n"; }
  o.overwrite = true;
  ExpectCameraUnreadable(ImportVideos(s.rig, o), o.out_dir, 1, cut);
  // No video that opens: nothing to import.
  std::vector<std::string> junk;
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    junk.push_back((dir / ("junk" + std::to_string(c) + ".mp4")).string());
    fs::copy_file(cut, junk.back(), fs::copy_options::overwrite_existing);
  }
  VideoImportOptions none = o;
  none.videos_dir.clear();
  none.videos = junk;
  none.out_dir = (dir / "none").string();
  std::string e = ErrorOf(s.rig, none);
  EXPECT_NE(e.find("no video can be opened"), std::string::npos) << e;
  // A camera without a video in the folder, or a video file that is not there, is a mistake.
  fs::remove(cut);
  e = ErrorOf(s.rig, o);
  EXPECT_NE(e.find("camera " + cam1 + " has no video"), std::string::npos) << e;
  none.videos[2] = (dir / "videos" / "nosuchfile.mp4").string();
  e = ErrorOf(s.rig, none);
  EXPECT_NE(e.find("nosuchfile.mp4' does not exist"), std::string::npos) << e;
}

TEST(VideoImport, ACleanPlateTooShortForTheKeyerIsRefused) {
  const Source& s = Sim();
  const fs::path dir = Scratch("plate");
  WriteCameraVideos(dir / "videos", "FFV1", ".mkv", true);
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  o.plate_from_s = 0;
  o.plate_to_s = 0.3;  // 9 frames at 30 fps
  std::string e = ErrorOf(s.rig, o);
  EXPECT_NE(e.find("9 frames"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 20"), std::string::npos) << e;
  // A take that overlaps the empty studio is refused too.
  o.plate_to_s = kPlates / kFps;
  o.frames = ParseVideoFrameRange("10:15", "--frames");
  e = ErrorOf(s.rig, o);
  EXPECT_NE(e.find("overlaps the clean-plate range"), std::string::npos) << e;
  // Plate videos of 10 frames, named by camera.
  VideoImportOptions v;
  v.out_dir = (dir / "session2").string();
  v.videos_dir = (dir / "videos").string();
  WritePlateVideos(dir / "plates", 10);
  v.plate_videos_dir = (dir / "plates").string();
  e = ErrorOf(s.rig, v);
  EXPECT_NE(e.find("camera " + s.rig.cameras[0].name), std::string::npos) << e;
  EXPECT_NE(e.find("10 frames"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 20"), std::string::npos) << e;
  // Without --frames the take is what follows the plate, numbered by its video frames.
  VideoImportOptions tail;
  tail.out_dir = (dir / "tail").string();
  tail.videos_dir = (dir / "videos").string();
  tail.plate_from_s = 0;
  tail.plate_to_s = kPlates / kFps;
  const VideoImportResult r = ImportVideos(s.rig, tail);
  EXPECT_EQ(r.first_frame, kPlates);
  EXPECT_EQ(r.frame_count, kFrames);
  EXPECT_TRUE(Equal(Session::Open(tail.out_dir).ReadFrame(0, kPlates), s.frames[0][0]));
  EXPECT_TRUE(Equal(Session::Open(tail.out_dir).ReadCleanPlate(0, 5), s.plates[0][5]));
}

TEST(VideoImport, AFlashFindsTheOffsets) {
  const Source& s = Sim();
  const fs::path dir = Scratch("flash");
  fs::create_directories(dir / "videos");
  // Each camera started a different number of frames early; at take frame 3 a flash lights the studio.
  const int lead[4] = {2, 5, 0, 3};
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    std::vector<cv::Mat> v;
    for (int k = 0; k < lead[c]; ++k) v.push_back(s.frames[std::size_t(c)][0]);
    for (int f = 0; f < kFrames; ++f) {
      cv::Mat img = s.frames[std::size_t(c)][std::size_t(f)].clone();
      if (f == 3) img += cv::Scalar(90, 90, 90);
      v.push_back(img);
    }
    WriteVideo(dir / "videos" / (s.rig.cameras[std::size_t(c)].name + ".mkv"), "FFV1", v);
  }
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  o.sync = VideoSync::kFlash;
  const VideoImportResult r = ImportVideos(s.rig, o);
  for (int c = 0; c < s.rig.CameraCount(); ++c) {
    EXPECT_EQ(r.cameras[std::size_t(c)].flash_frame, lead[c] + 3);
    EXPECT_EQ(r.cameras[std::size_t(c)].offset, lead[c]) << "camera " << c;
  }
  const Session session = Session::Open(o.out_dir);
  for (int c = 0; c < s.rig.CameraCount(); ++c)
    EXPECT_TRUE(Equal(session.ReadFrame(c, 5), s.frames[std::size_t(c)][5])) << "camera " << c;
  // Videos without a flash are refused, naming the camera.
  VideoImportOptions none = o;
  none.out_dir = (dir / "none").string();
  WriteCameraVideos(dir / "plain", "FFV1", ".mkv", false);
  none.videos_dir = (dir / "plain").string();
  const std::string e = ErrorOf(s.rig, none);
  EXPECT_NE(e.find("no flash"), std::string::npos) << e;
  EXPECT_NE(e.find("camera " + s.rig.cameras[0].name), std::string::npos) << e;
}

TEST(VideoImport, AFullDiskIsRefusedBeforeWriting) {
  const Source& s = Sim();
  const fs::path dir = Scratch("disk");
  WriteCameraVideos(dir / "videos", "FFV1", ".mkv", false);
  VideoImportOptions o;
  o.out_dir = (dir / "session").string();
  o.videos_dir = (dir / "videos").string();
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "1000", 1);
  const std::string e = ErrorOf(s.rig, o);
  ::unsetenv("HULLCAP_FREE_SPACE_BYTES");
  EXPECT_NE(e.find("not enough free disk space"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(o.out_dir + "/session.json"));
  // A second import into the same folder is refused unless asked to overwrite.
  ImportVideos(s.rig, o);
  EXPECT_NE(ErrorOf(s.rig, o).find("not empty"), std::string::npos);
  o.overwrite = true;
  EXPECT_EQ(ImportVideos(s.rig, o).frame_count, kFrames);
}

TEST(VideoImport, OptionsAreChecked) {
  VideoImportOptions o;
  EXPECT_NE(o.Check().find("out_dir"), std::string::npos);
  o.out_dir = "x";
  EXPECT_NE(o.Check().find("videos"), std::string::npos);
  o.videos_dir = "v";
  EXPECT_EQ(o.Check(), "");
  o.plate_from_s = 2;
  o.plate_to_s = 1;
  EXPECT_NE(o.Check().find("plate_to_s"), std::string::npos);
  o.plate_to_s = 3;
  o.plate_videos_dir = "p";
  EXPECT_NE(o.Check().find("either"), std::string::npos);
  EXPECT_THROW(ParseVideoFrameRange("a:b", "--frames"), InputError);
  EXPECT_EQ(ParseVideoFrameRange("5:", "--frames").count, -1);
  EXPECT_EQ(ParseVideoFrameRange("5:10", "--frames").first, 5);
  EXPECT_EQ(ParseVideoFrameRange("5:10", "--frames").count, 5);  // frames 5..9
  EXPECT_EQ(ParseVideoFrameRange("7", "--frames").count, 1);
  EXPECT_THROW(ParseVideoFrameRange("10:5", "--frames"), InputError);
  EXPECT_THROW(ParseVideoFrameRange("-1:5", "--frames"), InputError);
  std::map<std::string, int> offsets;
  EXPECT_THROW(ParseVideoOffset("cam03", &offsets, "--offset"), InputError);
  ParseVideoOffset("cam03=-2", &offsets, "--offset");
  EXPECT_EQ(offsets["cam03"], -2);
}

}  // namespace
}  // namespace hullcap::capture
