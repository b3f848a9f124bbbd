// `hullcap live --rig` from a rig's GigE Vision cameras, as an operator runs it: Aravis's fake network
// cameras (one process each) on loopback inside a private network namespace, a rig file naming them
// by serial, a capture profile, and clean plates of the same rig. The cameras' test pattern is no
// studio scene, so what is checked is the flow: framesets from every camera of the rig through the
// pipeline, the raw take recorded alongside, and each refusal a sentence naming the camera or file.
#include "capture/capture_profile.h"
#include "rigs/rig_io.h"
#include "session/session.h"
#include "tests/capture/fake_network_cameras.h"
#include "tests/capture/test_rig.h"
#include "tests/live/live_take.h"
#include "tests/studio_app/command_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
namespace cap = capture::testing;
using testing::Hullcap;

constexpr int kCameras = 4;

// True when this (parent) process is done: the body ran in the namespace, or cannot run here.
bool RunInNetworkNamespace() {
  if (cap::InTestNamespace()) return false;
  const std::string why = cap::FakeGigeUnavailableReason();
  if (!why.empty()) {
    std::printf("skipped: %s\n", why.c_str());
    return true;
  }
  EXPECT_EQ(cap::RunCurrentTestInNamespace("n"), 0);
  return true;
}

Rig NetworkRig(int n) {
  Rig rig = cap::SmallRig(n, 640, 480);
  rig.name = "loopback" + std::to_string(n);
  for (int i = 0; i < n; ++i) rig.cameras[std::size_t(i)].serial = cap::FakeGigeSerial(i);
  return rig;
}

// What the fake network cameras can do (as the GigE capture tests use them).
capture::CaptureProfile LoopbackProfile() {
  capture::CaptureProfile p;
  p.name = "loopback";
  p.pixel_format = capture::PixelFormat::kMono8;  // the fake camera's test pattern
  p.trigger = capture::TriggerMode::kSoftware;
  p.frame_rate = 8;          // the fake camera polls for triggers at 25 Hz
  p.packet_size = 8000;      // loopback MTU is 64 KiB
  p.packet_resend = false;   // the fake camera does not implement resend
  p.frame_retention_ms = 60;
  return p;
}

// A session of `rig` holding only clean plates, `plates` per camera: uniform noise, so wide a model
// that the test pattern keys as background (empty hulls are cheap to carve and track on a shared
// machine; the stages still run on every frameset taken).
std::string MakeCleanPlates(const fs::path& dir, const Rig& rig, int plates) {
  SessionInfo info;
  info.kind = SessionKind::kCleanPlate;
  SessionWriter w(dir.string(), info, rig);
  cv::RNG rng(1);
  for (int c = 0; c < rig.CameraCount(); ++c)
    for (int k = 0; k < plates; ++k) {
      cv::Mat img(rig.cameras[std::size_t(c)].height, rig.cameras[std::size_t(c)].width, CV_8UC3);
      rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
      w.WriteCleanPlate(c, k, img);
    }
  w.Finish();
  return dir.string();
}

// The files of one studio: rig, profile, clean plates, a body template.
struct Studio {
  fs::path dir;
  std::string rig, profile, plates, template_path;
  Rig rig_model;
};

Studio MakeStudio(const std::string& name, int cameras) {
  Studio s;
  s.dir = fs::temp_directory_path() / ("hullcap_live_rig_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(s.dir);
  fs::create_directories(s.dir);
  s.rig_model = NetworkRig(cameras);
  s.rig = (s.dir / "rig.json").string();
  SaveRig(s.rig_model, s.rig);
  s.profile = (s.dir / "profile.json").string();
  capture::SaveCaptureProfile(LoopbackProfile(), s.profile);
  s.plates = MakeCleanPlates(s.dir / "plates", s.rig_model, 3);
  s.template_path = testing::MakeLiveTake(s.dir / "take", 1).template_path;  // for its template
  return s;
}

std::string LiveArgs(const Studio& s) {
  return "live --rig " + s.rig + " --profile " + s.profile + " --clean-plate " + s.plates + " --template " +
         s.template_path + " --no-window --voxel 0.05";
}

void Clean(const Studio& s) {
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(s.dir);
}

TEST(LiveRig, FilmsTheRigsCamerasAndRecordsTheTakeAlongside) {
  if (RunInNetworkNamespace()) return;
  ASSERT_TRUE(cap::SetUpFakeGigeLoopback(kCameras));
  const Studio s = MakeStudio("films", kCameras);
  cap::FakeNetworkCameras cameras(kCameras);
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);

  // Headless, the figures written.
  const std::string stats = (s.dir / "stats.json").string();
  const testing::CommandRun run = Hullcap(LiveArgs(s) + " --duration 3 --progress 1 --stats " + stats);
  std::printf("%s\n", run.output.c_str());
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("cameras:"), std::string::npos) << "the cameras' own figures";
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
  EXPECT_GT(j.at("frames_in").get<int>(), 5);  // about 24 at 8 fps; the cameras' clock, not ours
  EXPECT_GT(j.at("frames_processed").get<int>(), 0);
  EXPECT_EQ(j.at("frames_in").get<int>(), j.at("frames_processed").get<int>() + j.at("frames_dropped").get<int>());
  EXPECT_EQ(j.at("cameras").get<int>(), kCameras);
  EXPECT_EQ(j.at("width").get<int>(), 640);
  EXPECT_EQ(j.at("height").get<int>(), 480);
  EXPECT_EQ(j.at("cameras_lost").get<int>(), 0);
  // The cameras' statistics are those of the rig's devices, by serial.
  const nlohmann::json& cams = j.at("capture").at("cameras");
  ASSERT_EQ(int(cams.size()), kCameras);
  for (int i = 0; i < kCameras; ++i) {
    EXPECT_EQ(cams[i].at("serial"), cap::FakeGigeSerial(i));
    EXPECT_GT(cams[i].at("completed").get<int>(), 0) << cams[i].dump();
  }
  EXPECT_GT(j.at("capture").at("framesets").at("complete").get<int>(), 0);

  // --record: the raw take of the same cameras, which `hullcap record` accepts.
  const std::string recording = (s.dir / "recording").string();
  const std::string stats2 = (s.dir / "stats2.json").string();
  const testing::CommandRun rec = Hullcap(LiveArgs(s) + " --duration 3 --progress 0 --record " + recording +
                                          " --stats " + stats2);
  std::printf("%s\n", rec.output.c_str());
  ASSERT_EQ(rec.code, 0) << rec.output;
  const nlohmann::json j2 = nlohmann::json::parse(testing::Slurp(stats2));
  EXPECT_GT(j2.at("frames_processed").get<int>(), 0);
  EXPECT_EQ(j2.at("cameras").get<int>(), kCameras);
  const testing::CommandRun check = Hullcap("record check " + recording);
  EXPECT_EQ(check.code, 0) << check.output;
  const std::string session = (s.dir / "session").string();
  const testing::CommandRun convert = Hullcap("record to-session " + recording + " --out " + session + " --quiet");
  ASSERT_EQ(convert.code, 0) << convert.output;
  const Session taken = Session::Open(session);
  ASSERT_EQ(taken.rig().CameraCount(), kCameras);
  for (int i = 0; i < kCameras; ++i) EXPECT_EQ(taken.rig().cameras[std::size_t(i)].serial, cap::FakeGigeSerial(i));
  // Every frameset written, whether or not the pipeline took it.
  EXPECT_GE(taken.info().frame_count, j2.at("frames_processed").get<int>());
  EXPECT_GE(taken.info().frame_count, int(j2.at("capture").at("framesets").at("written").get<int>()));
  // The recording holds every frameset; the pipeline was handed those its hand-in was free for.
  EXPECT_GE(j2.at("capture").at("framesets").at("written").get<int>(), j2.at("frames_in").get<int>());
  EXPECT_TRUE(taken.Check().ok()) << taken.Check().Summary();
  Clean(s);
}

TEST(LiveRig, ACameraNotOnTheNetworkIsNamedAndRefused) {
  if (RunInNetworkNamespace()) return;
  ASSERT_TRUE(cap::SetUpFakeGigeLoopback(kCameras));
  // The rig has one camera more than answer: the last one's serial is not served.
  const Studio s = MakeStudio("missing", kCameras + 1);
  cap::FakeNetworkCameras cameras(kCameras);
  ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
  const std::string stats = (s.dir / "stats.json").string();
  const testing::CommandRun run = Hullcap(LiveArgs(s) + " --duration 2 --stats " + stats);
  std::printf("%s\n", run.output.c_str());
  EXPECT_EQ(run.code, 2) << run.output;
  const Camera& absent = s.rig_model.cameras[kCameras];
  EXPECT_NE(run.output.find(absent.name + " (serial " + cap::FakeGigeSerial(kCameras) + ")"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("not found on the network"), std::string::npos) << run.output;
  // The cameras that are there are not named as missing.
  EXPECT_EQ(run.output.find("(serial " + cap::FakeGigeSerial(0) + ")"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(stats)) << "no figures of a run that never started";
  Clean(s);
}

// The kill comes once the first progress line says framesets came in, so the camera is lost mid-run.
struct RunWithLoss {
  int code = -1;
  std::string output;
  bool killed = false;
};

RunWithLoss RunKillingACamera(const std::string& command, const cap::FakeNetworkCameras& cameras, int camera) {
  RunWithLoss r;
  FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char line[4096];
  while (std::fgets(line, sizeof line, p)) {
    r.output += line;
    int in = 0;
    double t = 0;
    if (!r.killed && std::sscanf(line, " %lf s: %d in,", &t, &in) == 2 && in > 0) {
      cameras.Signal(camera, SIGKILL);
      r.killed = true;
    }
  }
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(LiveRig, ALostCameraIsToldAndTheRunGoesOnWithTheOthers) {
  if (RunInNetworkNamespace()) return;
  ASSERT_TRUE(cap::SetUpFakeGigeLoopback(kCameras));
  const Studio s = MakeStudio("lost", kCameras);
  const int lost = 2;
  const Camera& cam = s.rig_model.cameras[lost];
  const std::string sentence = "camera " + cam.name + " (serial " + cap::FakeGigeSerial(lost) + ") was lost at frameset";
  {
    cap::FakeNetworkCameras cameras(kCameras);
    ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
    const std::string stats = (s.dir / "stats.json").string();
    const RunWithLoss run = RunKillingACamera(
        std::string(HULLCAP_EXE) + " " + LiveArgs(s) + " --duration 6 --progress 0.5 --stats " + stats, cameras, lost);
    std::printf("%s\n", run.output.c_str());
    ASSERT_TRUE(run.killed) << run.output;
    EXPECT_EQ(run.code, 0) << run.output;
    EXPECT_NE(run.output.find(sentence), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("the live run continues without it"), std::string::npos) << run.output;
    const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
    EXPECT_EQ(j.at("cameras_lost").get<int>(), 1);
    const nlohmann::json& losses = j.at("capture").at("lost_cameras");
    ASSERT_EQ(losses.size(), 1u);
    EXPECT_EQ(losses[0].at("camera"), cam.name);
    EXPECT_EQ(losses[0].at("serial"), cap::FakeGigeSerial(lost));
    EXPECT_TRUE(j.at("capture").at("cameras")[lost].at("lost").get<bool>());
    // The others went on: framesets kept coming in after the loss.
    const int at = losses[0].at("at_seq").get<int>();
    EXPECT_GT(j.at("capture").at("cameras")[0].at("completed").get<int>(), at);
    EXPECT_GT(j.at("capture").at("cameras")[lost].at("missing").get<int>(), 0);
    EXPECT_GT(j.at("frames_processed").get<int>(), 0);
  }
  {
    // --on-camera-lost stop: the run ends there, its figures written, and the command fails.
    cap::FakeNetworkCameras cameras(kCameras);
    ASSERT_EQ(cameras.WaitForDiscovery(10), kCameras);
    const std::string stats = (s.dir / "stats_stop.json").string();
    const RunWithLoss run = RunKillingACamera(std::string(HULLCAP_EXE) + " " + LiveArgs(s) +
                                                  " --duration 30 --progress 0.5 --on-camera-lost stop --stats " + stats,
                                              cameras, lost);
    std::printf("%s\n", run.output.c_str());
    ASSERT_TRUE(run.killed) << run.output;
    EXPECT_EQ(run.code, 2) << run.output;
    EXPECT_NE(run.output.find(sentence), std::string::npos) << run.output;
    EXPECT_NE(run.output.find("the live run stops here"), std::string::npos) << run.output;
    const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
    EXPECT_EQ(j.at("cameras_lost").get<int>(), 1);
    // It stopped at the loss, not at the end of --duration: far fewer framesets than 30 s would bring.
    EXPECT_LT(j.at("frames_in").get<int>(), 8 * 30 / 2) << j.dump();
  }
  Clean(s);
}

// Refusals before any camera is opened (no network needed): each a sentence naming what is wrong.
TEST(LiveRig, BadInputIsRefusedWithASentence) {
  const Studio s = MakeStudio("input", kCameras);
  const std::string base = "live --rig " + s.rig + " --profile " + s.profile + " --template " + s.template_path +
                           " --no-window --duration 1";

  // No clean plate.
  testing::CommandRun r = Hullcap(base);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--clean-plate"), std::string::npos) << r.output;

  // A session without clean plates of one camera.
  const Rig& rig = s.rig_model;
  const std::string partial = (s.dir / "partial").string();
  {
    SessionWriter w(partial, SessionInfo{}, rig);
    for (int c = 0; c + 1 < rig.CameraCount(); ++c) w.WriteCleanPlate(c, 0, cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(90)));
    w.Finish();
  }
  r = Hullcap(base + " --clean-plate " + partial);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no clean plate of camera(s) " + rig.cameras.back().name), std::string::npos) << r.output;

  // Clean plates of another rig (fewer cameras; then another size).
  const std::string other = MakeCleanPlates(s.dir / "other", NetworkRig(kCameras - 1), 1);
  r = Hullcap(base + " --clean-plate " + other);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("filmed with another rig"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("it has " + std::to_string(kCameras - 1) + " cameras"), std::string::npos) << r.output;
  Rig smaller = NetworkRig(kCameras);
  for (Camera& c : smaller.cameras) c.width = 320, c.height = 240;
  const std::string small = MakeCleanPlates(s.dir / "small", smaller, 1);
  r = Hullcap(base + " --clean-plate " + small);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(rig.cameras[0].name + " is 320x240"), std::string::npos) << r.output;

  // A broken rig file: named.
  const std::string broken = (s.dir / "broken_rig.json").string();
  {
    std::string text = testing::Slurp(s.rig);
    text.resize(text.size() / 2);
    FILE* f = std::fopen(broken.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  r = Hullcap("live --rig " + broken + " --clean-plate " + s.plates + " --template " + s.template_path +
              " --no-window --duration 1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(broken), std::string::npos) << r.output;

  // A rig camera without a serial cannot be found on the network: named before anything is opened.
  Rig unnamed = rig;
  unnamed.cameras[1].serial.clear();
  const std::string unnamed_path = (s.dir / "unnamed_rig.json").string();
  SaveRig(unnamed, unnamed_path);
  r = Hullcap("live --rig " + unnamed_path + " --clean-plate " + s.plates + " --template " + s.template_path +
              " --no-window --duration 1");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("camera " + rig.cameras[1].name + " of the rig " + unnamed_path + " has no serial"),
            std::string::npos)
      << r.output;

  // --profile belongs to the rig's cameras; one source only.
  r = Hullcap("live --simulated --profile " + s.profile + " --template " + s.template_path + " --no-window");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--profile"), std::string::npos) << r.output;
  r = Hullcap("live --play " + s.plates + " --rig " + s.rig + " --template " + s.template_path + " --no-window");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("give one source"), std::string::npos) << r.output;
  Clean(s);
}

}  // namespace
}  // namespace hullcap
