// `hullcap live` as an operator runs it: a tiny simulated session played for two seconds, with the
// figures written to a stats file.
#include "tests/live/live_take.h"
#include "tests/support/osc_args.h"
#include "tests/studio_app/command_run.h"
#include "rigs/rig_io.h"
#include "studio_app/stream/skeleton_stream_format.h"
#include "tests/stream/udp_receiver.h"

#include <lo/lo.h>


#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using testing::Hullcap;

TEST(LiveCommandTest, PlaysASessionAndWritesTheFigures) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_command_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 2);
  const std::string stats = (dir / "stats.json").string();
  const std::string common = " --play " + take.session_dir + " --template " + take.template_path;

  const testing::CommandRun run =
      Hullcap("live" + common + " --duration 2 --fps 10 --no-window --progress 1 --stats " + stats);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("processed"), std::string::npos) << run.output;
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
  for (const char* field : {"frames_in", "frames_processed", "frames_dropped", "frames_flagged", "fps", "latency_ms",
                            "stage_ms", "duration_s", "cameras", "width", "height", "voxel_size"})
    EXPECT_TRUE(j.contains(field)) << field << " missing from " << j.dump();
  EXPECT_EQ(j.at("frames_in").get<int>(), 20);  // 2 s at 10 fps
  EXPECT_EQ(j.at("frames_in").get<int>(), j.at("frames_processed").get<int>() + j.at("frames_dropped").get<int>());
  EXPECT_GT(j.at("frames_processed").get<int>(), 0);
  for (const char* p : {"p50", "p95", "max"}) EXPECT_TRUE(j.at("latency_ms").contains(p)) << p;
  for (const char* s : {"key", "carve", "track"}) {
    EXPECT_TRUE(j.at("stage_ms").contains(s)) << s;
    EXPECT_GT(j.at("stage_ms").at(s).at("mean").get<double>(), 0) << s;
    EXPECT_TRUE(j.at("stage_ms").at(s).contains("p95")) << s;
  }
  EXPECT_EQ(j.at("cameras").get<int>(), 8);
  EXPECT_EQ(j.at("width").get<int>(), 320);
  EXPECT_EQ(j.at("height").get<int>(), 240);
  EXPECT_DOUBLE_EQ(j.at("voxel_size").get<double>(), 0.01);
  EXPECT_GT(j.at("duration_s").get<double>(), 1.5);

  const testing::CommandRun no_source = Hullcap("live --template " + take.template_path + " --no-window");
  EXPECT_NE(no_source.code, 0);
  EXPECT_NE(no_source.output.find("--play"), std::string::npos) << no_source.output;

  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

// --stream-to: every processed frame's pose goes out as a skeleton stream (docs/streaming.md) while
// the take plays; a socket here receives the description and one frame per processed frameset; and
// --osc-to sends the same frames as OSC bundles to a liblo server here.
TEST(LiveCommandTest, StreamsEveryPoseAsItIsReady) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_stream_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 2);
  testing::UdpReceiver rx;
  const int port = rx.port();
  lo_server osc = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);
  ASSERT_NE(osc, nullptr);
  std::vector<std::pair<std::string, int>> osc_seen;
  lo_server_add_method(
      osc, nullptr, nullptr,
      [](const char* path, const char*, lo_arg** argv, int, lo_message, void* user) {
        static_cast<std::vector<std::pair<std::string, int>>*>(user)->push_back(
            {path, std::string(path) == "/hullcap/frame" ? testing::OscArg<std::int32_t>(argv[0]) : -1});
        return 0;
      },
      &osc_seen);

  const std::string stats = (dir / "stats.json").string();
  const testing::CommandRun run =
      Hullcap("live --play " + take.session_dir + " --template " + take.template_path +
              " --duration 1 --fps 10 --wait --no-window --progress 0 --stats " + stats +
              " --stream-to 127.0.0.1:" + std::to_string(port) + " --osc-to 127.0.0.1:" +
              std::to_string(lo_server_get_port(osc)));
  while (lo_server_recv_noblock(osc, 200) > 0) {
  }
  lo_server_free(osc);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("streamed"), std::string::npos) << run.output;
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));

  int descriptions = 0, frames = 0, ok = 0;
  std::size_t joints = 0;
  for (const std::vector<std::uint8_t>& b : rx.Drain(300)) {
    const stream::MessageHeader h = stream::DecodeMessageHeader(b.data(), b.size());
    if (h.type == stream::MessageType::kDescription) {
      joints = stream::DecodeSkeletonDescription(b.data(), b.size()).joints.size();
      ++descriptions;
      continue;
    }
    const stream::SkeletonFrame f = stream::DecodeSkeletonFrame(b.data(), b.size());
    ++frames;
    if (f.status != stream::FrameStatus::kOk) continue;
    ++ok;
    ASSERT_EQ(f.joints.size(), joints);
    for (const stream::JointPose& jp : f.joints) {  // a person standing in the studio, not garbage
      EXPECT_TRUE(jp.position.allFinite());
      EXPECT_GT(jp.position.z(), -0.2f);
      EXPECT_LT(jp.position.z(), 2.3f);
    }
  }
  EXPECT_GE(descriptions, 1);
  EXPECT_EQ(joints, 21u);  // the export rig: 17 tracked joints, clavicles and toes
  EXPECT_EQ(frames, j.at("frames_processed").get<int>());
  EXPECT_GT(ok, 0);
  // The same frames as OSC: a frame's joints may span two bundles, each led by its frame message.
  int osc_frames = 0, osc_joints = 0, last = -1;
  for (const auto& [path, frame] : osc_seen) {
    if (path == "/hullcap/frame") {
      osc_frames += frame != last;
      last = frame;
    } else {
      osc_joints += path.rfind("/hullcap/joint/", 0) == 0;
    }
  }
  EXPECT_EQ(osc_frames, frames) << run.output;
  EXPECT_GE(osc_joints, ok * 21);
  EXPECT_NE(run.output.find("OSC: " + std::to_string(frames) + " frames"), std::string::npos) << run.output;
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

// --simulated: a take rendered first and streamed by the in-process Aravis fake cameras.
TEST(LiveCommandTest, StreamsASimulatedTakeThroughTheFakeCameras) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_simulated_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 1);  // for its template
  const std::string rig = (dir / "rig.json").string();
  SaveRig(testing::LiveTakeRig(), rig);
  const std::string stats = (dir / "stats.json").string();
  const std::string kept = (dir / "simulated").string();
  const testing::CommandRun run =
      Hullcap("live --simulated --rig " + rig + " --sim-frames 3 --sim-out " + kept + " --template " +
              take.template_path + " --duration 2 --fps 10 --no-window --stats " + stats);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("cameras:"), std::string::npos) << run.output;  // the cameras' own figures
  EXPECT_TRUE(fs::is_regular_file(fs::path(kept) / "session.json"));
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
  EXPECT_GT(j.at("frames_in").get<int>(), 5);  // about 20 at 10 fps; the cameras' clock, not ours
  EXPECT_GT(j.at("frames_processed").get<int>(), 0);
  EXPECT_EQ(j.at("frames_in").get<int>(), j.at("frames_processed").get<int>() + j.at("frames_dropped").get<int>());
  EXPECT_EQ(j.at("cameras").get<int>(), 8);
  EXPECT_EQ(j.at("width").get<int>(), 320);
  EXPECT_EQ(j.at("height").get<int>(), 240);
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

// --record: the raw take recorded whole while its framesets go through the pipeline; the recording
// then converts to a session as `hullcap record`'s does.
TEST(LiveCommandTest, RecordsTheRawTakeWhileRunningLive) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_record_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 1);  // for its template
  const std::string rig = (dir / "rig.json").string();
  SaveRig(testing::LiveTakeRig(), rig);
  const std::string stats = (dir / "stats.json").string();
  const std::string recording = (dir / "recording").string();
  const testing::CommandRun run =
      Hullcap("live --simulated --rig " + rig + " --sim-frames 3 --template " + take.template_path +
              " --duration 2 --fps 10 --no-window --record " + recording + " --stats " + stats);
  ASSERT_EQ(run.code, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
  EXPECT_GT(j.at("frames_processed").get<int>(), 0);
  EXPECT_EQ(j.at("frames_in").get<int>(), j.at("frames_processed").get<int>() + j.at("frames_dropped").get<int>());
  // The recording holds every frameset of the run (about 20 at 10 fps), more than the pipeline kept.
  const std::string session = (dir / "session").string();
  const testing::CommandRun convert = Hullcap("record to-session " + recording + " --out " + session);
  ASSERT_EQ(convert.code, 0) << convert.output;
  const nlohmann::json info = nlohmann::json::parse(testing::Slurp(fs::path(session) / "session.json"));
  EXPECT_GE(info.at("frame_count").get<int>(), 15) << info.dump();
  EXPECT_GE(info.at("frame_count").get<int>(), j.at("frames_processed").get<int>());
  // Refused: --record with --play (already recorded), and an existing folder.
  EXPECT_NE(Hullcap("live --play " + session + " --template " + take.template_path + " --no-window --record " +
                    (dir / "again").string()).code, 0);
  EXPECT_NE(Hullcap("live --simulated --rig " + rig + " --sim-frames 3 --template " + take.template_path +
                    " --duration 1 --no-window --record " + recording).code, 0);
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap
