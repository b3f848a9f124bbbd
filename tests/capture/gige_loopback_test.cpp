// Real GigE Vision on loopback: Aravis's fake network cameras (arv-fake-gv-camera-0.8, one process
// per camera) inside a private network namespace this test makes itself (unshare -rn), so only
// 127.x addresses of that namespace are ever used. Discovered, configured, software-triggered
// together and recorded; then again with simulated packet loss.
#include "capture/devices.h"
#include "capture/recorder.h"
#include "capture/recording_convert.h"
#include "capture/recording_reader.h"
#include "session/session.h"

#include "fake_network_cameras.h"
#include "namespace_runner.h"
#include "common/input_error.h"
#include "test_rig.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <mutex>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

namespace hullcap::capture {
namespace {
namespace fs = std::filesystem;

constexpr int kCameras = 4;

std::string FreshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hullcap_gige_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

using testing::FakeGigeSerial;
using testing::FakeNetworkCameras;

// Inside the namespace: loopback up, one address per camera.
void SetUpLoopback(int n) { ASSERT_TRUE(testing::SetUpFakeGigeLoopback(n)); }

bool RunInNetworkNamespace() {
  if (testing::InTestNamespace()) return false;  // we are the child: run the body
  const std::string why = testing::FakeGigeUnavailableReason();
  if (!why.empty()) {
    std::printf("skipped: %s\n", why.c_str());
    return true;
  }
  EXPECT_EQ(testing::RunCurrentTestInNamespace("n"), 0);
  return true;
}

Rig NetworkRig(int n) {
  Rig rig = testing::SmallRig(n, 640, 480);
  for (int i = 0; i < n; ++i) rig.cameras[std::size_t(i)].serial = FakeGigeSerial(i);
  return rig;
}

CaptureProfile TriggeredProfile() {
  CaptureProfile p;
  p.name = "loopback";
  p.pixel_format = PixelFormat::kMono8;  // the fake camera's test pattern is Mono8
  p.trigger = TriggerMode::kSoftware;
  p.frame_rate = 8;        // the fake camera polls for triggers at 25 Hz
  p.packet_size = 8000;    // loopback MTU is 64 KiB
  p.packet_resend = false;  // the fake camera does not implement resend
  p.frame_retention_ms = 60;
  return p;
}

// The fake camera's pattern: pixel (x, y) of frame id i is (x + y + i) mod 255.
bool IsRamp(const std::vector<std::uint8_t>& img, std::uint64_t id) {
  for (int y = 0; y < 480; y += 7)
    for (int x = 0; x < 640; x += 5)
      if (img[std::size_t(y) * 640 + std::size_t(x)] != (std::uint64_t(x + y) + id) % 255) return false;
  return true;
}

TEST(GigeLoopback, DiscoversConfiguresTriggersAndRecordsOneFramePerTrigger) {
  if (RunInNetworkNamespace()) return;
  SetUpLoopback(kCameras);
  FakeNetworkCameras cameras(kCameras, 0);
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);

  // What `hullcap devices` shows.
  const std::vector<DeviceInfo> devices = DiscoverDevices();
  const Rig rig = NetworkRig(kCameras);
  const RigDeviceMatch match = MatchRig(rig, devices);
  EXPECT_TRUE(match.missing.empty());
  for (const auto& [name, d] : match.found) EXPECT_EQ(d.address.rfind("127.0.0.", 0), 0u) << d.address;
  const DeviceDescription desc = DescribeDevice(match.found[0].second.id);
  EXPECT_EQ(desc.error, "");
  EXPECT_NE(std::find(desc.pixel_formats.begin(), desc.pixel_formats.end(), "Mono8"), desc.pixel_formats.end());

  // A camera of the rig that is not there is named with its serial.
  Rig bigger = NetworkRig(kCameras + 1);
  RecordOptions missing;
  missing.out_dir = FreshDir("missing");
  missing.rig = bigger;
  missing.profile = TriggeredProfile();
  missing.discovery_timeout_s = 1;
  try {
    Record(missing);
    ADD_FAILURE() << "a missing camera must be refused";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(bigger.cameras[kCameras].name + " (serial " + FakeGigeSerial(kCameras) + ")"), std::string::npos) << m;
  }
  EXPECT_NE(MatchRig(bigger, devices).MissingSentence(bigger.name).find(FakeGigeSerial(kCameras)), std::string::npos);

  RecordOptions o;
  o.out_dir = FreshDir("triggered");
  o.rig = rig;
  o.profile = TriggeredProfile();
  o.seconds = 2.5;
  const RecordResult r = Record(o);
  std::printf("%s\n", r.Summary().c_str());
  for (const std::string& line : r.stats.Table()) std::printf("%s\n", line.c_str());
  for (const FeatureReport& f : r.configuration)
    if (f.camera == rig.cameras[0].name) std::printf("  %s\n", f.Describe().c_str());
  ASSERT_EQ(r.status, RecordStatus::kComplete) << r.message;
  EXPECT_GE(r.stats.framesets.triggers, 12u);
  EXPECT_EQ(r.stats.framesets.incomplete_kept, 0u);
  EXPECT_EQ(r.stats.dropped_framesets(), 0u);
  EXPECT_EQ(r.stats.total_failed(), 0u);

  const Recording rec = Recording::Open(o.out_dir);
  EXPECT_EQ(rec.source(), "devices");
  // One frameset per trigger, one frame per trigger per camera: consecutive triggers, consecutive
  // frame ids, every image the camera's pattern for its id.
  ASSERT_GE(rec.FramesetCount(), int(r.stats.framesets.triggers) - 1);
  std::vector<std::uint8_t> raw;
  std::vector<std::uint64_t> last_id(kCameras, 0);
  for (int i = 0; i < rec.FramesetCount(); ++i) {
    ASSERT_EQ(rec.Frameset(i).seq, i) << "trigger sequence";
    ASSERT_TRUE(rec.Frameset(i).Complete());
    for (int c = 0; c < kCameras; ++c) {
      RecordedFrameInfo info;
      std::string err;
      ASSERT_TRUE(rec.ReadRaw(i, c, &raw, &info, &err)) << err;
      if (i > 0) {
        EXPECT_EQ(info.frame_id, last_id[std::size_t(c)] + 1) << "camera " << c << " frameset " << i;
      }
      last_id[std::size_t(c)] = info.frame_id;
      EXPECT_TRUE(IsRamp(raw, info.frame_id)) << "camera " << c << " frameset " << i;
    }
  }
  fs::remove_all(o.out_dir);
}

TEST(GigeLoopback, EveryFrameLostToPacketLossIsDetectedCountedAndReported) {
  if (RunInNetworkNamespace()) return;
  SetUpLoopback(kCameras);
  FakeNetworkCameras cameras(kCameras, 6);  // 6 lost packets per thousand
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
  RecordOptions o;
  o.out_dir = FreshDir("lossy");
  o.rig = NetworkRig(kCameras);
  o.profile = TriggeredProfile();
  o.seconds = 3;
  const RecordResult r = Record(o);
  std::printf("%s\n", r.Summary().c_str());
  for (const std::string& line : r.stats.Table()) std::printf("%s\n", line.c_str());
  ASSERT_EQ(r.status, RecordStatus::kComplete) << r.message;
  EXPECT_GT(r.stats.total_failed(), 0u) << "packet loss must make some frames fail";
  std::uint64_t missing_packets = 0;
  for (const CameraStats& c : r.stats.cameras) missing_packets += c.missing_packets;
  EXPECT_GT(missing_packets, 0u);

  // The recording agrees with the statistics: every failed frame is a flagged slot, every other
  // slot holds a correct image, and each trigger has its frameset.
  const Recording rec = Recording::Open(o.out_dir);
  std::vector<int> failed(kCameras, 0), ok(kCameras, 0);
  std::vector<std::uint8_t> raw;
  for (int i = 0; i < rec.FramesetCount(); ++i) {
    const RecordingFrameset& f = rec.Frameset(i);
    EXPECT_EQ(f.seq, i);
    for (int c = 0; c < kCameras; ++c) {
      if (f.state[std::size_t(c)] == SlotState::kFilled) {
        RecordedFrameInfo info;
        ASSERT_TRUE(rec.ReadRaw(i, c, &raw, &info));
        EXPECT_TRUE(IsRamp(raw, info.frame_id)) << "a damaged frame was recorded as complete";
        ++ok[std::size_t(c)];
      } else {
        EXPECT_EQ(f.state[std::size_t(c)], SlotState::kFailed) << "lost packets fail a frame; they never lose it silently";
        ++failed[std::size_t(c)];
      }
    }
  }
  for (int c = 0; c < kCameras; ++c) {
    const CameraStats& s = r.stats.cameras[std::size_t(c)];
    // A frame in flight when recording stopped may be counted but not recorded.
    EXPECT_LE(std::uint64_t(failed[std::size_t(c)]), s.failed) << s.name;
    EXPECT_LE(s.failed, std::uint64_t(failed[std::size_t(c)]) + 1) << s.name;
    EXPECT_LE(std::uint64_t(ok[std::size_t(c)]), s.completed) << s.name;
    EXPECT_LE(s.completed, std::uint64_t(ok[std::size_t(c)]) + 1) << s.name;
  }
  EXPECT_GE(rec.FramesetCount(), int(r.stats.framesets.triggers) - 1);

  // The session has exactly the good frames; every failed one is a flagged gap.
  SessionExportOptions eo;
  eo.session_dir = o.out_dir + "_session";
  const SessionExportResult ex = ExportSession(rec, eo);
  const Session session = Session::Open(eo.session_dir);
  const SessionCheck check = session.Check();
  int total_failed = 0, total_ok = 0;
  for (int c = 0; c < kCameras; ++c) {
    total_failed += failed[std::size_t(c)];
    total_ok += ok[std::size_t(c)];
  }
  EXPECT_EQ(check.frames_present, total_ok);
  EXPECT_EQ(int(check.issues.size()), total_failed);
  EXPECT_EQ(ex.frames_missing, total_failed);
  EXPECT_EQ(int(ex.flagged.size()), [&] {
    int n = 0;
    for (int i = 0; i < rec.FramesetCount(); ++i) n += !rec.Frameset(i).Complete();
    return n;
  }());
  fs::remove_all(o.out_dir);
  fs::remove_all(eo.session_dir);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A camera that vanishes mid-take: `sig` reaches its process `after_s` into streaming (SIGKILL: gone;
// SIGSTOP: frozen, continued `resume_after_s` later when > 0).
struct LostCameraRun {
  RecordResult result;
  std::vector<std::string> notices;
  double stop_s = 0;  // from the end of the requested time to Record returning
};

LostCameraRun RecordLosingCamera(const FakeNetworkCameras& cameras, RecordOptions o, int lost, int sig, double after_s,
                                 double resume_after_s) {
  LostCameraRun run;
  std::mutex m;
  o.notice = [&](const std::string& s) {
    std::lock_guard<std::mutex> lock(m);
    run.notices.push_back(s);
    std::printf("operator told: %s\n", s.c_str());
  };
  std::atomic<bool> streaming{false};
  o.progress = [&](const CaptureStats&) { streaming = true; };  // about 1 s into streaming
  std::atomic<bool> done{false};
  std::thread saboteur([&] {
    while (!streaming && !done) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (done) return;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, after_s - 1.0)));
    cameras.Signal(lost, sig);
    if (resume_after_s > 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(resume_after_s));
      cameras.Signal(lost, SIGCONT);
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  run.result = Record(o);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done = true;
  saboteur.join();
  run.stop_s = total - std::min(total, run.result.seconds);
  std::printf("%s\n", run.result.Summary().c_str());
  for (const std::string& line : run.result.stats.Table()) std::printf("%s\n", line.c_str());
  std::printf("Record returned %.2f s after streaming ended\n", run.stop_s);
  return run;
}

// What every lost-camera recording must hold: consecutive framesets (none silently dropped), the
// lost camera missing from every frameset from its loss on, the others present throughout, every
// frame intact, and the loss counted in the statistics and reported by the check.
void ExpectLossRecorded(const RecordOptions& o, const LostCameraRun& run, int lost) {
  const RecordResult& r = run.result;
  const std::string name = o.rig.cameras[std::size_t(lost)].name;
  ASSERT_EQ(r.stats.lost.size(), 1u) << r.message;
  const CameraLoss& loss = r.stats.lost[0];
  EXPECT_EQ(loss.name, name);
  EXPECT_EQ(loss.serial, FakeGigeSerial(lost));
  const std::string where = "camera " + name + " (serial " + FakeGigeSerial(lost) + ") was lost at frameset " + std::to_string(loss.at_seq);
  ASSERT_EQ(run.notices.size(), 1u);
  EXPECT_NE(run.notices[0].find(where), std::string::npos) << run.notices[0];
  EXPECT_NE(r.message.find(where), std::string::npos) << r.message;
  EXPECT_GT(loss.at_seq, 0);
  EXPECT_GE(loss.detected_s, loss.last_frame_s + 0.9 * o.camera_lost_timeout_s);
  EXPECT_LE(loss.detected_s, loss.last_frame_s + o.camera_lost_timeout_s + 1.0) << "detected late";
  EXPECT_TRUE(r.stats.cameras[std::size_t(lost)].lost);

  const Recording rec = Recording::Open(o.out_dir);
  const RecordingCheckResult check = rec.Check();
  EXPECT_TRUE(check.ok()) << check.Summary();
  ASSERT_FALSE(check.notes.empty());
  EXPECT_NE(check.notes[0].find(where), std::string::npos) << check.Summary();
  ASSERT_EQ(rec.FramesetCount(), int(r.framesets_written));
  int lost_slots = 0;
  for (int i = 0; i < rec.FramesetCount(); ++i) {
    const RecordingFrameset& f = rec.Frameset(i);
    ASSERT_EQ(f.seq, i) << "a frameset was dropped";
    for (int c = 0; c < kCameras; ++c) {
      const SlotState st = f.state[std::size_t(c)];
      if (c == lost && f.seq >= loss.at_seq) {
        EXPECT_EQ(st, SlotState::kMissing) << "frameset " << i;
        ++lost_slots;
      } else if (c == lost && f.seq == loss.at_seq - 1) {
        EXPECT_NE(st, SlotState::kMissing) << "its last frame";
      } else if (c != lost) {
        EXPECT_EQ(st, SlotState::kFilled) << "camera " << c << " frameset " << i;
      }
    }
  }
  EXPECT_EQ(std::uint64_t(lost_slots), r.stats.cameras[std::size_t(lost)].missing);
  // stats.json says the same.
  const auto stats = nlohmann::json::parse(rec.StatsJson());
  ASSERT_EQ(stats["lost_cameras"].size(), 1u);
  EXPECT_EQ(stats["lost_cameras"][0]["camera"], name);
  EXPECT_EQ(stats["lost_cameras"][0]["at_seq"], loss.at_seq);
  EXPECT_EQ(stats["cameras"][lost]["missing"], lost_slots);
  EXPECT_EQ(stats["cameras"][lost]["lost"], true);
}

TEST(GigeLoopback, AKilledCameraIsReportedAndTheOthersRecordOn) {
  if (RunInNetworkNamespace()) return;
  SetUpLoopback(kCameras);
  FakeNetworkCameras cameras(kCameras, 0);
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
  RecordOptions o;
  o.out_dir = FreshDir("killed");
  o.rig = NetworkRig(kCameras);
  o.profile = TriggeredProfile();
  o.seconds = 5;
  const int lost = 2;
  const LostCameraRun run = RecordLosingCamera(cameras, o, lost, SIGKILL, 1.5, 0);
  const RecordResult& r = run.result;
  ASSERT_EQ(r.status, RecordStatus::kComplete) << r.message;
  ExpectLossRecorded(o, run, lost);
  if (HasFailure()) return;
  EXPECT_NE(r.message.find("continues without it"), std::string::npos) << r.message;
  const std::int64_t at = r.stats.lost[0].at_seq;
  // The others went on at the frame rate once it was lost: no stall while it failed to answer
  // (until then each frameset waits for it up to the frameset timeout).
  EXPECT_GE(double(r.framesets_written - std::uint64_t(at)), 0.7 * o.profile.frame_rate * (r.seconds - r.stats.lost[0].detected_s));
  EXPECT_LT(run.stop_s, 20.0) << "bounded by Aravis's acknowledge timeouts for the lost camera, never a hang";

  // The tools go on over it: check reports the loss, to-session flags the camera's frames, key and
  // carve flag them and finish.
  const std::string session = o.out_dir + "_session", out = o.out_dir + "_cli.txt";
  const std::string exe = HULLCAP_EXE;
  ASSERT_EQ(testing::Shell(exe + " record check " + o.out_dir + " > " + out + " 2>&1"), 0);
  std::string text = Slurp(out);
  EXPECT_NE(text.find("was lost at frameset " + std::to_string(at)), std::string::npos) << text;
  ASSERT_EQ(testing::Shell(exe + " record to-session " + o.out_dir + " --out " + session + " --quiet > " + out + " 2>&1"), 0)
      << Slurp(out);
  text = Slurp(out);
  EXPECT_NE(text.find("was lost at frameset"), std::string::npos) << text;
  const Session s = Session::Open(session);
  const SessionCheck sc = s.Check();
  const std::string cam = o.rig.cameras[lost].name;
  int flagged = 0;
  for (const auto& issue : sc.issues) flagged += issue.camera == cam;
  // Its frames missing since the loss, and the one it was sending when killed (a failed buffer) if so.
  int not_recorded = 0;
  {
    const Recording rec = Recording::Open(o.out_dir);
    for (int i = 0; i < rec.FramesetCount(); ++i) not_recorded += rec.Frameset(i).state[lost] != SlotState::kFilled;
  }
  EXPECT_GE(not_recorded, int(r.stats.cameras[lost].missing));
  EXPECT_LE(not_recorded, int(r.stats.cameras[lost].missing) + 1);
  EXPECT_EQ(flagged, not_recorded) << "every lost frame flagged, nothing else";
  EXPECT_EQ(int(sc.issues.size()), flagged);
  // (The fake cameras' test pattern is no studio scene: every silhouette is flagged for its content;
  // what matters here is that the lost camera's frames are flagged as missing and nothing stops.)
  for (const char* stage : {"key", "carve"}) {
    const int rc = testing::Shell(exe + " " + stage + " " + session + " > " + out + " 2>&1");
    text = Slurp(out);
    std::printf("hullcap %s: exit %d\n%s\n", stage, rc, text.substr(0, 300).c_str());
    EXPECT_EQ(rc, 0) << stage << ": " << text;
  }
  const int first_frame = int(s.info().first_frame), frames = s.info().frame_count;
  const auto keying = nlohmann::json::parse(Slurp(session + "/silhouettes/keying.json"));
  int key_missing = 0;
  for (const auto& f : keying["cameras"][lost]["frames"]) {
    const bool missing = std::find(f["flags"].begin(), f["flags"].end(), "missing") != f["flags"].end();
    if (f["frame"].get<int>() >= first_frame + at) {
      EXPECT_TRUE(missing) << "keyer, frame " << f["frame"];
    }
    key_missing += missing;
  }
  EXPECT_EQ(key_missing, flagged);
  const auto carve = nlohmann::json::parse(Slurp(session + "/hulls/carve.json"));
  EXPECT_EQ(carve["complete"], true);
  ASSERT_EQ(int(carve["frames"].size()), frames) << "carve went over every frame";
  for (const auto& f : carve["frames"]) {
    if (f["frame"].get<int>() < first_frame + at) continue;
    bool named = false;
    for (const auto& u : f["unknown_cameras"])
      named |= u["camera"] == cam && u["why"].get<std::string>().find("missing") != std::string::npos;
    EXPECT_TRUE(named) << "carve, frame " << f["frame"] << ": the lost camera's silhouette is flagged missing";
  }
  fs::remove_all(o.out_dir);
  fs::remove_all(session);
  fs::remove(out);
}

TEST(GigeLoopback, AStoppedCameraIsLostAndStaysOutWhenItResumes) {
  if (RunInNetworkNamespace()) return;
  SetUpLoopback(kCameras);
  FakeNetworkCameras cameras(kCameras, 0);
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
  RecordOptions o;
  o.out_dir = FreshDir("stopped");
  o.rig = NetworkRig(kCameras);
  o.profile = TriggeredProfile();
  o.seconds = 8;
  const int lost = 1;
  // Frozen for 4 s: longer than the loss timeout (1 s) and the fake camera's heartbeat timeout (3 s).
  const LostCameraRun run = RecordLosingCamera(cameras, o, lost, SIGSTOP, 1.5, 4.0);
  const RecordResult& r = run.result;
  ASSERT_EQ(r.status, RecordStatus::kComplete) << r.message;
  ExpectLossRecorded(o, run, lost);
  EXPECT_LT(run.stop_s, 20.0) << "bounded by Aravis's acknowledge timeouts for the lost camera, never a hang";
  fs::remove_all(o.out_dir);
}

TEST(GigeLoopback, ALostCameraCanStopTheRecordingCleanly) {
  if (RunInNetworkNamespace()) return;
  SetUpLoopback(kCameras);
  FakeNetworkCameras cameras(kCameras, 0);
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
  RecordOptions o;
  o.out_dir = FreshDir("stop_on_loss");
  o.rig = NetworkRig(kCameras);
  o.profile = TriggeredProfile();
  o.seconds = 6;
  o.on_camera_lost = CameraLostPolicy::kStop;
  const int lost = 3;
  const LostCameraRun run = RecordLosingCamera(cameras, o, lost, SIGKILL, 1.5, 0);
  const RecordResult& r = run.result;
  EXPECT_EQ(r.status, RecordStatus::kCameraLost) << r.message;
  EXPECT_FALSE(r.ok());
  ExpectLossRecorded(o, run, lost);
  EXPECT_NE(r.message.find("the recording stops here"), std::string::npos) << r.message;
  // It stopped when the camera was lost: the last frameset written soon after the detection.
  EXPECT_LE(double(r.last_seq), double(r.stats.lost[0].at_seq) +
                                    o.profile.frame_rate * (r.stats.lost[0].detected_s - r.stats.lost[0].last_frame_s) + 4)
      << "it stopped when the camera was lost";
  EXPECT_LT(double(r.framesets_written), 0.6 * o.profile.frame_rate * o.seconds);
  EXPECT_EQ(Recording::Open(o.out_dir).state(), "camera lost");
  fs::remove_all(o.out_dir);
}

}  // namespace
}  // namespace hullcap::capture
