// `hullcap live` as an operator runs it: a tiny simulated session played for two seconds, with the
// figures written to a stats file.
#include "tests/live/live_take.h"
#include "tests/studio_app/command_run.h"
#include "rigs/rig_io.h"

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

  // No window exists yet: the command says so instead of pretending.
  const testing::CommandRun windowed = Hullcap("live" + common + " --duration 1");
  EXPECT_NE(windowed.code, 0);
  EXPECT_NE(windowed.output.find("--no-window"), std::string::npos) << windowed.output;
  const testing::CommandRun no_source = Hullcap("live --template " + take.template_path + " --no-window");
  EXPECT_NE(no_source.code, 0);
  EXPECT_NE(no_source.output.find("--play"), std::string::npos) << no_source.output;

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

}  // namespace
}  // namespace hullcap
