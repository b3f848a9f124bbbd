// The simulated studio through the real acquisition code: in-process Aravis fake cameras whose
// buffers are filled from a frame provider, streamed, assembled, recorded and converted.
#include "capture/camera_array.h"
#include "capture/recorder.h"
#include "capture/recording_convert.h"
#include "capture/recording_reader.h"

#include "namespace_runner.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "synthetic_frames.h"
#include "test_rig.h"
#include "tests/support/time_scale.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/core.hpp>

#include <sys/mount.h>
#include <sys/resource.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>

namespace hullcap::capture {
namespace {
namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hullcap_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

constexpr int kPrepared = 30;

SimulatedStudioOptions SyntheticStudio(const Rig& rig) {
  SimulatedStudioOptions s;
  s.prepared_frames = kPrepared;
  s.provider = [rig](int camera, std::uint64_t seq, cv::Mat& out) {
    const Camera& c = rig.cameras[std::size_t(camera)];
    out = testing::SyntheticFrame(camera, seq, c.width, c.height);
  };
  return s;
}

TEST(SimulatedStudio, SixteenCamerasRecordLosslesslyAtFullRate) {
  const Rig rig = LoadRig(std::string(HULLCAP_SOURCE_DIR) + "/rigs/studio16_640x480.json");
  ASSERT_EQ(rig.CameraCount(), 16);
  RecordOptions o;
  o.out_dir = FreshDir("sixteen");
  o.rig = rig;
  o.profile.pixel_format = PixelFormat::kBayerRG8;
  o.profile.frame_rate = 30;
  o.simulated = true;
  o.simulation = SyntheticStudio(rig);
  o.seconds = 3.0;
  o.writer.fsync = FsyncPolicy::kNone;
  const RecordResult r = Record(o);
  std::printf("%s\n", r.Summary().c_str());
  for (const std::string& line : r.stats.Table()) std::printf("%s\n", line.c_str());
  ASSERT_EQ(r.status, RecordStatus::kComplete) << r.message;
  if (!r.priority_note.empty()) std::printf("%s\n", r.priority_note.c_str());
  // A build slower than the product (a sanitizer's) cannot stream 16 cameras at 30 fps on 2 cores:
  // there framesets are dropped and slots fail, and what is asserted is what still holds: frames
  // were recorded, every recorded frame is exactly its source frame, in order, and the counts agree.
  const bool full_speed = hullcap::testing::RunsAtFullSpeed();
  if (full_speed) {
    EXPECT_GE(r.framesets_written, 80u);
    // Full rate: every camera at >= 29.5 fps measured from its timestamps, nothing dropped.
    for (const CameraStats& c : r.stats.cameras) {
      EXPECT_GE(c.fps, 29.5) << c.name;
      EXPECT_EQ(c.failed, 0u) << c.name;
    }
    EXPECT_EQ(r.stats.dropped_framesets(), 0u);
    EXPECT_EQ(r.stats.framesets.incomplete_kept, 0u);
    EXPECT_EQ(r.stats.total_underruns(), 0u);
  } else {
    EXPECT_GE(r.framesets_written, 1u);
  }
  EXPECT_EQ(r.stats.framesets.written, r.framesets_written);

  // The recording holds exactly what the sensors saw: frameset seq k shows source frame k.
  const Recording rec = Recording::Open(o.out_dir);
  EXPECT_EQ(rec.state(), "complete");
  ASSERT_EQ(rec.FramesetCount(), int(r.framesets_written));
  // The sensor data of source frame k of camera c, computed once.
  std::map<std::pair<int, int>, std::vector<std::uint8_t>> source_raw;
  auto source = [&](int c, std::int64_t seq) -> const std::vector<std::uint8_t>& {
    auto& v = source_raw[{c, int(seq % kPrepared)}];
    if (v.empty()) {
      v.resize(FrameBytes(640, 480, PixelFormat::kBayerRG8));
      BgrToRaw(testing::SyntheticFrame(c, std::uint64_t(seq) % kPrepared, 640, 480), PixelFormat::kBayerRG8, v.data());
    }
    return v;
  };
  std::vector<std::uint8_t> raw, expected(FrameBytes(640, 480, PixelFormat::kBayerRG8));
  int compared = 0;
  for (int i = 0; i < rec.FramesetCount(); ++i) {
    const RecordingFrameset& f = rec.Frameset(i);
    if (i > 0) {
      if (full_speed) {
        EXPECT_EQ(f.seq, rec.Frameset(i - 1).seq + 1);
      } else {
        EXPECT_GT(f.seq, rec.Frameset(i - 1).seq);  // dropped framesets leave gaps, never disorder
      }
    }
    for (int c = 0; c < 16; ++c) {
      if (f.state[std::size_t(c)] != SlotState::kFilled) continue;  // counted by the rate checks above
      std::string err;
      ASSERT_TRUE(rec.ReadRaw(i, c, &raw, nullptr, &err)) << err;
      ASSERT_EQ(raw, source(c, f.seq)) << "frameset seq " << f.seq << " camera " << c;
      ++compared;
    }
  }
  if (full_speed) {
    EXPECT_EQ(compared, 16 * rec.FramesetCount() - int(r.stats.framesets.incomplete_kept));
  } else {
    EXPECT_GE(compared, 1);
  }

  // Into the session format and back: the demosaiced frames re-mosaic to the very same sensor data.
  SessionExportOptions eo;
  eo.session_dir = o.out_dir + "_session";
  eo.frameset_count = std::min(8, rec.FramesetCount());
  const SessionExportResult ex = ExportSession(rec, eo);
  const Session session = Session::Open(eo.session_dir);
  if (full_speed) {
    EXPECT_EQ(ex.frames_written, 8 * 16);
    EXPECT_EQ(ex.frames_missing, 0);
    EXPECT_TRUE(session.Check().ok()) << session.Check().Summary();
    EXPECT_EQ(session.info().frame_count, 8);
  } else {
    // Gaps between the framesets, and failed slots, are missing frames of the session.
    EXPECT_EQ(ex.frames_written + ex.frames_missing, 16 * session.info().frame_count);
    EXPECT_EQ(session.Check().frames_present, ex.frames_written);
  }
  for (int k = 0; k < session.info().frame_count; ++k)
    for (int c = 0; c < 16; c += 5) {
      const cv::Mat frame = session.ReadFrame(c, session.first_frame() + k);
      if (!full_speed && frame.empty()) continue;  // a missing frame (counted above)
      ASSERT_FALSE(frame.empty());
      BgrToRaw(frame, PixelFormat::kBayerRG8, expected.data());
      ASSERT_EQ(expected, source(c, ex.first_seq + k)) << "session frame " << k << " camera " << c;
    }
  fs::remove_all(o.out_dir);
  fs::remove_all(eo.session_dir);
}

TEST(SimulatedStudio, Rgb8SessionEqualsTheSourceFramesExactly) {
  const Rig rig = testing::SmallRig(16, 320, 240);
  RecordOptions o;
  o.out_dir = FreshDir("rgb");
  o.rig = rig;
  o.profile.pixel_format = PixelFormat::kRGB8;
  // Exactness, not rate, is tested here: a slow rate leaves the free-running fake cameras headroom
  // on a loaded machine, so no frame time is missed; a slower build slows it as much, for the same.
  o.profile.frame_rate = 10 / hullcap::testing::TimeScale();
  o.simulated = true;
  o.simulation = SyntheticStudio(rig);
  o.max_framesets = 12;
  o.seconds = 5 * hullcap::testing::TimeScale();  // a limit: the 12 framesets end it
  o.writer.fsync = FsyncPolicy::kNone;
  const RecordResult r = Record(o);
  ASSERT_EQ(r.status, RecordStatus::kComplete) << r.message;
  EXPECT_EQ(r.framesets_written, 12u);
  const Recording rec = Recording::Open(o.out_dir);
  SessionExportOptions eo;
  eo.session_dir = o.out_dir + "_session";
  const SessionExportResult ex = ExportSession(rec, eo);
  EXPECT_EQ(ex.frame_count, 12);
  const Session session = Session::Open(eo.session_dir);
  ASSERT_TRUE(session.Check({true}).ok()) << session.Check().Summary();
  for (int k = 0; k < 12; ++k)
    for (int c = 0; c < 16; ++c) {
      const cv::Mat frame = session.ReadFrame(c, session.first_frame() + k);
      const cv::Mat source = testing::SyntheticFrame(c, std::uint64_t(ex.first_seq + k) % kPrepared, 320, 240);
      ASSERT_EQ(cv::norm(frame, source, cv::NORM_INF), 0.0) << "frame " << k << " camera " << c;
    }
  // And back to a raw recording: identical sensor data.
  RecordingImportOptions io;
  io.recording_dir = o.out_dir + "_again";
  const RecordingImportResult im = ImportSession(eo.session_dir, io);
  EXPECT_EQ(im.frames_written, 12 * 16);
  const Recording again = Recording::Open(io.recording_dir);
  std::vector<std::uint8_t> a, b;
  ASSERT_EQ(again.Frameset(0).seq, rec.Frameset(0).seq);  // frame indices survive the round trip
  for (int k = 0; k < 12; ++k)
    for (int c = 0; c < 16; ++c) {
      ASSERT_TRUE(rec.ReadRaw(k, c, &a));
      ASSERT_TRUE(again.ReadRaw(k, c, &b));
      ASSERT_EQ(a, b);
    }
  for (const auto& d : {o.out_dir, eo.session_dir, io.recording_dir}) fs::remove_all(d);
}

TEST(SimulatedStudio, ReportsFallbackFeaturesAndNamesRefusedOnes) {
  const Rig rig = testing::SmallRig(2, 160, 120);
  CameraArrayOptions ao;
  ao.cameras = CameraSpecsFromRig(rig);
  ao.simulated = true;
  ao.simulation = SyntheticStudio(rig);
  ao.simulation.prepared_frames = 1;
  ao.profile.exposure_us = 5000;
  ao.profile.gain = 2;
  ao.profile.pixel_format = PixelFormat::kMono8;
  {
    CameraArray array(ao);
    std::map<std::string, FeatureReport> by_feature;
    for (const FeatureReport& f : array.configuration())
      if (f.camera == rig.cameras[0].name) by_feature[f.feature] = f;
    ASSERT_TRUE(by_feature.count("ExposureTime"));
    EXPECT_NE(by_feature["ExposureTime"].note.find("ExposureTimeAbs"), std::string::npos);  // the fake lacks SFNC ExposureTime
    EXPECT_EQ(std::stod(by_feature["ExposureTime"].applied), 5000);
    ASSERT_TRUE(by_feature.count("Gain"));
    EXPECT_NE(by_feature["Gain"].note.find("GainRaw"), std::string::npos);
    EXPECT_EQ(by_feature["PixelFormat"].applied, "Mono8");
    EXPECT_NEAR(array.frame_rate(), 30.0, 0.01);
  }
  // A hardware line trigger (the studio's sync generator).
  {
    CameraArrayOptions line = ao;
    line.profile.trigger = TriggerMode::kLine;
    line.profile.trigger_source = "Line0";
    line.profile.trigger_activation = "";
    CameraArray array(line);
    std::map<std::string, std::string> applied;
    for (const FeatureReport& f : array.configuration())
      if (f.camera == rig.cameras[0].name) applied[f.feature] = f.applied;
    EXPECT_EQ(applied["TriggerMode"], "On");
    EXPECT_EQ(applied["TriggerSource"], "Line0");
    // A line trigger gives no trigger numbers, so real cameras group by timestamp; the simulated
    // studio's fake cameras free-run on their exposure grid whatever the trigger says.
    EXPECT_EQ(line.profile.EffectiveGrouping(false), Grouping::kTimestamp);
    EXPECT_TRUE(array.grouped_by_trigger());
    line.profile.trigger_source = "Line7";
    try {
      CameraArray bad(line);
      ADD_FAILURE() << "an absent trigger line must be refused";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("feature TriggerSource: value 'Line7' is not offered"), std::string::npos)
          << e.what();
    }
  }
  // A feature the camera lacks and a value it refuses are named with the camera.
  ao.profile.features = {{"Gain", "3"}, {"AcquisitionFrameRate", "5000"}};
  try {
    CameraArray array(ao);
    FAIL() << "expected the profile to be refused";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera " + rig.cameras[1].name), std::string::npos) << m;
    EXPECT_NE(m.find("feature Gain: the camera lacks this feature"), std::string::npos) << m;
    EXPECT_NE(m.find("feature AcquisitionFrameRate: refused '5000'"), std::string::npos) << m;
  }
  // A region the sensor cannot give (the fake sensor is 2048 wide).
  const Rig wide = testing::SmallRig(2, 2560, 1440);
  ao.cameras = CameraSpecsFromRig(wide);
  ao.profile.features.clear();
  try {
    CameraArray array(ao);
    FAIL() << "expected the region to be refused";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera " + wide.cameras[0].name), std::string::npos) << m;
    EXPECT_NE(m.find("Width"), std::string::npos) << m;
  }
}

TEST(SimulatedStudio, LiveHookSeesEveryFramesetInBgr) {
  const Rig rig = testing::SmallRig(4, 160, 120);
  RecordOptions o;
  o.out_dir = FreshDir("hook");
  o.rig = rig;
  o.profile.pixel_format = PixelFormat::kBayerGB8;
  o.simulated = true;
  o.simulation = SyntheticStudio(rig);
  o.max_framesets = 20;
  o.seconds = 5 * hullcap::testing::TimeScale();  // a limit: the 20 framesets end it
  o.live_hook_every_frameset = true;
  int calls = 0, mismatched = 0;
  std::vector<std::uint8_t> a(FrameBytes(160, 120, PixelFormat::kBayerGB8)), b(a.size());
  o.live_hook = [&](const LiveFrameset& f) {
    ++calls;
    ASSERT_EQ(f.images.size(), 4u);
    for (int c = 0; c < 4; ++c) {
      ASSERT_EQ(f.images[std::size_t(c)].type(), CV_8UC3);
      BgrToRaw(f.images[std::size_t(c)], PixelFormat::kBayerGB8, a.data());
      BgrToRaw(testing::SyntheticFrame(c, std::uint64_t(f.seq) % kPrepared, 160, 120), PixelFormat::kBayerGB8, b.data());
      mismatched += a != b;
    }
  };
  const RecordResult r = Record(o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(calls, 20);
  EXPECT_EQ(r.live_framesets, 20u);
  EXPECT_EQ(mismatched, 0);
  fs::remove_all(o.out_dir);
}

// A tmpfs of the given options mounted at `dir` (inside the test's mount namespace).
::testing::AssertionResult MountTmpfs(const std::string& dir, const char* options) {
  fs::create_directories(dir);
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, options) == 0) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "mount tmpfs at " << dir << ": " << std::strerror(errno);
}

// A recording of the in-process simulated studio, 4 cameras at 160 x 120 in Mono8, into out_dir.
RecordOptions SimulatedMono8Recording(const std::string& out_dir) {
  RecordOptions o;
  o.out_dir = out_dir;
  o.rig = testing::SmallRig(4, 160, 120);
  o.profile.pixel_format = PixelFormat::kMono8;
  o.simulated = true;
  o.simulation = SyntheticStudio(o.rig);
  return o;
}

TEST(SimulatedStudio, AFullDiskStopsTheRecorderCleanly) {
  if (!testing::InTestNamespace()) {
    const std::string why = testing::NamespaceUnavailableReason("m");
    if (!why.empty()) GTEST_SKIP() << "skipped: " << why;
    EXPECT_EQ(testing::RunCurrentTestInNamespace("m"), 0);
    return;
  }
  const std::string mnt = FreshDir("fulldisk");
  ASSERT_TRUE(MountTmpfs(mnt, "size=2m"));
  RecordOptions o = SimulatedMono8Recording(mnt + "/rec");
  o.seconds = 4;
  o.writer.reserve_bytes = 64 << 10;
  // Four seconds do not fit on 2 MB: the recorder refuses before it starts, writing nothing.
  try {
    Record(o);
    ADD_FAILURE() << "the recording was not refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not enough free disk space for a recording of 120 framesets"),
              std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(o.out_dir));
  // The disk had room when the recording started and something else filled it (the free space the
  // recorder sees at the start stands in for that): it stops cleanly, what it wrote intact.
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "1000000000000", 1);
  const RecordResult r = Record(o);
  ::unsetenv("HULLCAP_FREE_SPACE_BYTES");
  std::printf("%s\n", r.Summary().c_str());
  EXPECT_EQ(r.status, RecordStatus::kDiskFull);
  EXPECT_NE(r.message.find("No space left on device"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("intact"), std::string::npos) << r.message;
  EXPECT_GT(r.framesets_written, 5u);
  EXPECT_LT(r.framesets_written, 100u);
  {
    const Recording rec = Recording::Open(o.out_dir);
    EXPECT_EQ(rec.state(), "disk full");
    EXPECT_EQ(rec.FramesetCount(), int(r.framesets_written));
    EXPECT_TRUE(rec.Check().ok());
    EXPECT_NE(rec.StatsJson().find("\"status\": \"disk full\""), std::string::npos);
  }  // files closed: the tmpfs can go
  EXPECT_EQ(::umount(mnt.c_str()), 0) << std::strerror(errno);
  std::error_code ec;
  fs::remove_all(mnt, ec);
}

// A read-only disk: a recording on it still opens with everything it holds, and converting it to a
// session there, or recording there, is refused with a sentence naming the folder and the reason.
TEST(SimulatedStudio, AReadOnlyFolderIsRefusedAndNothingIsLost) {
  if (!testing::InTestNamespace()) {
    const std::string why = testing::NamespaceUnavailableReason("m");
    if (!why.empty()) GTEST_SKIP() << "skipped: " << why;
    EXPECT_EQ(testing::RunCurrentTestInNamespace("m"), 0);
    return;
  }
  const std::string mnt = FreshDir("readonly");
  ASSERT_TRUE(MountTmpfs(mnt, "size=128m"));
  RecordOptions o = SimulatedMono8Recording(mnt + "/rec");
  o.max_framesets = 5;
  o.seconds = 5 * hullcap::testing::TimeScale();  // a limit: the 5 framesets end it
  const RecordResult first = Record(o);
  ASSERT_TRUE(first.ok()) << first.message;
  ASSERT_EQ(::mount("tmpfs", mnt.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr), 0) << std::strerror(errno);
  {
    const Recording rec = Recording::Open(o.out_dir);
    EXPECT_EQ(rec.FramesetCount(), int(first.framesets_written));
    EXPECT_TRUE(rec.Check().ok());
    SessionExportOptions eo;
    eo.session_dir = mnt + "/session";
    try {
      ExportSession(rec, eo);
      ADD_FAILURE() << "the conversion onto a read-only disk was not refused";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(mnt), std::string::npos) << m;
      EXPECT_NE(m.find("Read-only file system"), std::string::npos) << m;
    }
  }
  o.out_dir = mnt + "/rec2";
  try {
    const RecordResult r = Record(o);
    EXPECT_FALSE(r.ok());
    EXPECT_NE(r.message.find(mnt), std::string::npos) << r.message;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(mnt), std::string::npos) << m;
    EXPECT_NE(m.find("Read-only file system"), std::string::npos) << m;
  }
  {
    const Recording rec = Recording::Open(mnt + "/rec");
    EXPECT_EQ(rec.FramesetCount(), int(first.framesets_written));
  }
  EXPECT_EQ(::umount(mnt.c_str()), 0) << std::strerror(errno);
  std::error_code ec;
  fs::remove_all(mnt, ec);
}

}  // namespace
}  // namespace hullcap::capture
