// `hullcap stream` end to end: a tracked session (a synthetic body moving for 12 frames at 30 fps,
// frame 5 failed, frame 11 never tracked) played to a UDP socket of the test, and to the Blender
// add-on (python/blender/hullcap_live_link.py) in a headless Blender when one is installed, whose
// armature must put every bone where the stream put its joint.
#include "icp/tracking_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "skeleton/forward_kinematics.h"
#include "skeleton/template_io.h"
#include "studio_app/stream/skeleton_stream_format.h"
#include "studio_app/stream/skeleton_stream_rig.h"
#include "tests/support/synthetic_body.h"
#include "tests/support/osc_args.h"

#include "../studio_app/command_run.h"

#include "tests/stream/udp_receiver.h"

#include <gtest/gtest.h>
#include <lo/lo.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using testing::CommandRun;
using testing::Hullcap;
using testing::Slurp;

constexpr int kFrames = 12, kFailed = 5, kUntracked = 11;

using Receiver = testing::UdpReceiver;

class StreamCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hullcap_stream_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = kFrames;
    info.fps = 30;
    SessionWriter writer(dir_.string(), info, MakeRingRig(RingRigOptions{}));
    writer.Finish();
    SaveTemplate(MakeSyntheticTemplate(body_), (dir_ / "template.json").string());
    std::mt19937 rng(8);
    const BodyPose a = RandomPose(body_, RandomPoseOptions{}, rng), b = RandomPose(body_, RandomPoseOptions{}, rng);
    std::vector<TrackedFrame> frames;
    fs::create_directories(dir_ / "tracking");
    for (int f = 0; f < kFrames; ++f) {
      if (f == kUntracked) continue;
      TrackedFrame t;
      t.frame = f;
      if (f == kFailed) {
        t.fit.status = FitStatus::kFailed;
        t.fit.reason = "frame 5: only 120 hull points";
      } else {
        const double s = double(f) / (kFrames - 1);
        BodyPose p = a;
        p.root_position = (1 - s) * a.root_position + s * b.root_position;
        for (std::size_t j = 0; j < p.angles.size(); ++j) p.angles[j] = (1 - s) * a.angles[j] + s * b.angles[j];
        t.fit.status = f == 3 ? FitStatus::kPoor : FitStatus::kOk;
        if (f == 3) t.fit.reason = "few inliers";
        t.fit.pose = p;
        t.fit.world_from_joint = ForwardKinematics(body_.model, p);
        t.fit.inlier_ratio = 0.95;
        t.fit.residual_rms = 0.004;
      }
      char name[32];
      std::snprintf(name, sizeof name, "%06d.json", f);
      SaveTrackedFrame(body_.model, t, (dir_ / "tracking" / name).string());
      // What the command reads back: the pose file (rounded).
      frames.push_back(LoadTrackedFrame(body_.model, (dir_ / "tracking" / name).string()));
    }
    tracked_ = frames;
    TrackingRunInfo run;
    run.session = dir_.string();
    run.template_path = (dir_ / "template.json").string();
    run.fps = 30;
    WriteTrackingSummary(body_.model, frames, run, (dir_ / "tracking").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  const TrackedFrame* Tracked(int frame) const {
    for (const TrackedFrame& t : tracked_)
      if (t.frame == frame) return &t;
    return nullptr;
  }

  SyntheticBody body_ = MakeSyntheticBody();
  std::vector<TrackedFrame> tracked_;
  fs::path dir_;
};

TEST_F(StreamCliTest, PlaysEveryFrameOfTheSessionToTheSocket) {
  Receiver rx;
  const CommandRun r = Hullcap("stream " + dir_.string() + " --fps 0 --stream-to 127.0.0.1:" + std::to_string(rx.port()));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("streamed 12 frames (2 failed)"), std::string::npos) << r.output;
  const auto datagrams = rx.Drain();
  ASSERT_EQ(datagrams.size(), std::size_t(kFrames + 1)) << r.output;  // the description, then every frame
  const stream::SkeletonDescription d = stream::DecodeSkeletonDescription(datagrams[0].data(), datagrams[0].size());
  ASSERT_EQ(d.joints.size(), 21u);
  EXPECT_EQ(d.joints[0].name, "Hips");
  EXPECT_FLOAT_EQ(d.fps, 30.f);
  for (int f = 0; f < kFrames; ++f) {
    const auto& b = datagrams[std::size_t(f) + 1];
    const stream::SkeletonFrame sf = stream::DecodeSkeletonFrame(b.data(), b.size());
    EXPECT_EQ(sf.frame, std::uint32_t(f));
    EXPECT_EQ(sf.skeleton_id, d.skeleton_id);
    EXPECT_EQ(sf.timestamp_ns, std::int64_t(f * 1e9 / 30.0));
    const stream::FrameStatus want = f == kFailed || f == kUntracked ? stream::FrameStatus::kFailed
                                     : f == 3                         ? stream::FrameStatus::kPoor
                                                                      : stream::FrameStatus::kOk;
    EXPECT_EQ(sf.status, want) << "frame " << f;
    if (want == stream::FrameStatus::kFailed) {
      EXPECT_TRUE(sf.joints.empty());
      continue;
    }
    ASSERT_EQ(sf.joints.size(), d.joints.size());
    // Every tracked joint where its pose file puts it (hullcap names: the same as the model's).
    const TrackedFrame* t = Tracked(f);
    ASSERT_NE(t, nullptr);
    for (std::size_t j = 0; j < d.joints.size(); ++j) {
      const int k = body_.model.Find(d.joints[j].name);
      if (k < 0) continue;  // a clavicle or a toe
      EXPECT_LT((sf.joints[j].position.cast<double>() - t->fit.world_from_joint[std::size_t(k)].translation()).norm(), 1e-5)
          << d.joints[j].name << " at frame " << f;
    }
  }
}

int CountOsc(const char* path, const char*, lo_arg** argv, int, lo_message, void* user) {
  auto* seen = static_cast<std::vector<std::pair<std::string, int>>*>(user);
  seen->push_back({path, std::string(path) == "/hullcap/frame" ? testing::OscArg<std::int32_t>(argv[0]) : -1});
  return 0;
}

// --osc-to: the same frames as OSC bundles, one frame message each and the joints of every frame
// that was not failed.
TEST_F(StreamCliTest, SendsTheFramesAsOscBundlesToo) {
  Receiver rx;
  lo_server osc = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);
  ASSERT_NE(osc, nullptr);
  std::vector<std::pair<std::string, int>> seen;
  lo_server_add_method(osc, nullptr, nullptr, CountOsc, &seen);
  const CommandRun r = Hullcap("stream " + dir_.string() + " --fps 0 --stream-to 127.0.0.1:" + std::to_string(rx.port()) +
                               " --osc-to 127.0.0.1:" + std::to_string(lo_server_get_port(osc)));
  while (lo_server_recv_noblock(osc, 200) > 0) {
  }
  lo_server_free(osc);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("OSC: 12 frames in 22 bundles"), std::string::npos) << r.output;  // 10 split in two
  std::vector<int> frames;
  int joints = 0;
  for (const auto& [path, frame] : seen) {
    if (path == "/hullcap/frame") frames.push_back(frame);
    else joints += path.rfind("/hullcap/joint/", 0) == 0;
  }
  std::vector<int> want;  // every frame once, twice when its joints took two bundles
  for (int f = 0; f < kFrames; ++f)
    for (int k = 0; k < (f == kFailed || f == kUntracked ? 1 : 2); ++k) want.push_back(f);
  EXPECT_EQ(frames, want);
  EXPECT_EQ(joints, (kFrames - 2) * 21);  // the failed and the untracked frame carry none
  const CommandRun bad = Hullcap("stream " + dir_.string() + " --osc-to nowhere");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("--osc-to 'nowhere' is not HOST:PORT"), std::string::npos) << bad.output;
}

TEST_F(StreamCliTest, BadOptionsAreRefusedNamingThem) {
  CommandRun r = Hullcap("stream " + dir_.string() + " --stream-to localhost");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("--stream-to 'localhost' is not HOST:PORT"), std::string::npos) << r.output;
  r = Hullcap("stream " + dir_.string() + " --names nonsense");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("nonsense"), std::string::npos) << r.output;
  r = Hullcap("stream " + (dir_ / "missing").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
}

// Without --stream-to the stream goes to this computer only, from `hullcap stream` and `hullcap live`.
TEST_F(StreamCliTest, TheStreamGoesToThisComputerByDefault) {
  CommandRun r = Hullcap("stream --help");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("127.0.0.1:14747"), std::string::npos) << r.output;
  r = Hullcap("live --help");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("127.0.0.1:14747"), std::string::npos) << r.output;
}

// The Blender side: loads the add-on from its file, listens on the port, writes `ready`, then runs
// the add-on's timer function until the last frame has arrived (or 40 s passed) and compares.
const char* kBlenderScript = R"PY(
import bpy, sys, json, time, importlib.util
sys.dont_write_bytecode = True  # no __pycache__ beside the add-on in the source tree
argv = sys.argv[sys.argv.index('--') + 1:]
addon_path, port, ready_path, expected_path = argv[0], int(argv[1]), argv[2], argv[3]
spec = importlib.util.spec_from_file_location('hullcap_live_link', addon_path)
addon = importlib.util.module_from_spec(spec)
spec.loader.exec_module(addon)
addon.register()
assert addon.bl_info['name'] == 'hullcap Live Link'
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
assert bpy.ops.hullcap.live_link_start(host='127.0.0.1', port=port) == {'FINISHED'}
assert addon.LINK.listening and bpy.app.timers.is_registered(addon.live_link_timer)
open(ready_path, 'w').write('ready')
expected = json.load(open(expected_path))
# Background Blender runs no event loop, so the test calls the add-on's own timer function.
deadline = time.monotonic() + 40
while time.monotonic() < deadline and addon.LINK.last_frame != expected['last_frame']:
    interval = addon.live_link_timer()
    assert interval is not None
    time.sleep(interval)
link = addon.LINK
print('LIVE_LINK', link.frames, 'frames', link.applied, 'applied', link.lost, 'lost', link.rejected, 'rejected', link.message)
assert link.last_frame == expected['last_frame'], ('the last frame never arrived', link.last_frame)
assert link.last_status == 'failed', link.last_status
arm = bpy.data.objects['hullcap']
assert arm.type == 'ARMATURE'
names = [b.name for b in arm.data.bones]
assert names == expected['names'], names
bpy.context.view_layer.update()
worst = 0.0
for name, want in expected['joints'].items():
    pb = arm.pose.bones[name]
    head = arm.matrix_world @ pb.head
    tail = arm.matrix_world @ pb.tail
    worst = max(worst, max(abs(head[i] - want['head'][i]) for i in range(3)),
                max(abs(tail[i] - want['tail'][i]) for i in range(3)))
print('BLENDER_WORST_M', worst)
assert worst < 1e-3, worst
bpy.ops.hullcap.live_link_stop()
assert not link.listening
)PY";

int FreeUdpPort() {
  Receiver r;  // bound to a free port, closed again at once
  return r.port();
}

TEST_F(StreamCliTest, BlenderAddonDrivesAnArmatureFromTheStream) {
  if (std::system("command -v blender > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "Blender is not installed (apt-get install blender); the live link check is skipped";
  // Expected: the last frame with a pose (10), as the stream's rig computes it from the pose file.
  const stream::SkeletonStreamRig rig(body_.model, 30);
  const stream::SkeletonDescription& d = rig.description();
  const stream::SkeletonFrame last = rig.Frame(kUntracked - 1, 0, Tracked(kUntracked - 1)->fit);
  std::ostringstream js;
  js.precision(9);
  js << "{\"last_frame\":" << kUntracked << ",\"names\":[";
  for (std::size_t j = 0; j < d.joints.size(); ++j) js << (j ? "," : "") << "\"" << d.joints[j].name << "\"";
  js << "],\"joints\":{";
  for (std::size_t j = 0; j < d.joints.size(); ++j) {
    const Eigen::Vector3f h = last.joints[j].position;
    const Eigen::Vector3f t = h + last.joints[j].rotation * Eigen::Vector3f(0, d.joints[j].bone_length, 0);
    js << (j ? "," : "") << "\"" << d.joints[j].name << "\":{\"head\":[" << h.x() << "," << h.y() << "," << h.z()
       << "],\"tail\":[" << t.x() << "," << t.y() << "," << t.z() << "]}";
  }
  js << "}}";
  std::ofstream(dir_ / "expected.json") << js.str();
  std::ofstream(dir_ / "check.py") << kBlenderScript;
  const int port = FreeUdpPort();
  const fs::path ready = dir_ / "ready", log = dir_ / "blender.log";
  const std::string cmd = "blender -b --factory-startup --python-exit-code 1 --python " + (dir_ / "check.py").string() +
                          " -- " + HULLCAP_LIVE_LINK + " " + std::to_string(port) + " " + ready.string() + " " +
                          (dir_ / "expected.json").string() + " > " + log.string() + " 2>&1";
  int blender_rc = -1;
  std::atomic<bool> blender_done{false};
  std::thread blender([&] {
    blender_rc = std::system(cmd.c_str());
    blender_done = true;
  });
  // Wait for the add-on to listen (Blender's start-up; no time limit is asserted, 60 s at most).
  for (int i = 0; i < 600 && !fs::exists(ready) && !blender_done; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CommandRun r;
  if (fs::exists(ready)) r = Hullcap("stream " + dir_.string() + " --stream-to 127.0.0.1:" + std::to_string(port));
  blender.join();
  const std::string out = Slurp(log);
  ASSERT_TRUE(fs::exists(ready)) << "the add-on never started listening:\n" << out;
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(WIFEXITED(blender_rc) && WEXITSTATUS(blender_rc) == 0) << out;
  EXPECT_NE(out.find("BLENDER_WORST_M"), std::string::npos) << out;
  std::printf("%s\n", out.substr(out.find("LIVE_LINK") == std::string::npos ? 0 : out.find("LIVE_LINK")).c_str());
}

}  // namespace
}  // namespace hullcap
