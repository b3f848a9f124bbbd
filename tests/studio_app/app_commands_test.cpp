// hullcap export, hullcap report and config files, run as an operator runs them: the hullcap program
// on a tracked session (a synthetic body's poses written as pose files, one frame failed, one never
// tracked), checked against the poses that were written.
#include "icp/tracking_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"
#include "skeleton/template_io.h"

#include "command_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using testing::CommandRun;
using testing::Hullcap;
using testing::Lines;
using testing::RunCommand;
using testing::Slurp;

// Five frames: 0, 1 and 3 tracked ok, 2 failed, 4 without a pose file.
class TrackedSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hullcap_app_commands_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = 5;
    info.fps = 25;
    SessionWriter writer(dir_.string(), info, MakeRingRig(RingRigOptions{}));
    writer.Finish();
    template_path_ = (dir_ / "template.json").string();
    SaveTemplate(MakeSyntheticTemplate(body_), template_path_);
    std::mt19937 rng(5);
    std::vector<TrackedFrame> frames;
    for (int f = 0; f < 4; ++f) {
      TrackedFrame t;
      t.frame = f;
      if (f == 2) {
        t.fit.status = FitStatus::kFailed;
        t.fit.reason = "frame 2: only 120 hull points";
      } else {
        t.fit.status = FitStatus::kOk;
        t.fit.pose = RandomPose(body_, RandomPoseOptions{}, rng);
        t.fit.world_from_joint = ForwardKinematics(body_.model, t.fit.pose);
        t.fit.inlier_ratio = 0.95;
        t.fit.residual_rms = 0.004;
        poses_[f] = t.fit.world_from_joint;
      }
      char name[32];
      std::snprintf(name, sizeof name, "%06d.json", f);
      fs::create_directories(dir_ / "tracking");
      SaveTrackedFrame(body_.model, t, (dir_ / "tracking" / name).string());
      frames.push_back(t);
    }
    TrackingRunInfo run;
    run.session = dir_.string();
    run.template_path = template_path_;
    run.fps = 25;
    WriteTrackingSummary(body_.model, frames, run, (dir_ / "tracking").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  SyntheticBody body_ = MakeSyntheticBody();
  fs::path dir_;
  std::string template_path_;
  std::map<int, std::vector<Eigen::Isometry3d>> poses_;
};

TEST_F(TrackedSessionTest, ExportWritesEveryFrameAndFlagsTheOnesWithoutAPose) {
  const CommandRun r = Hullcap("export " + dir_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("frame 2: fit failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("frame 4: not tracked"), std::string::npos) << r.output;
  const fs::path out = dir_ / "export";
  // BVH: one motion line per session frame at the session's rate; failed frames hold the last pose.
  const std::string bvh = Slurp(out / "motion.bvh");
  EXPECT_NE(bvh.find("Frames: 5"), std::string::npos);
  EXPECT_NE(bvh.find("Frame Time: 0.04"), std::string::npos);
  std::vector<std::string> motion;
  bool in_motion = false;
  for (const std::string& l : Lines(out / "motion.bvh")) {
    if (l.rfind("Frame Time", 0) == 0) {
      in_motion = true;
      continue;
    }
    if (in_motion && !l.empty()) motion.push_back(l);
  }
  ASSERT_EQ(motion.size(), 5u);
  EXPECT_EQ(motion[2], motion[1]);
  EXPECT_EQ(motion[4], motion[3]);
  EXPECT_NE(motion[1], motion[0]);
  // Joint centres: the written poses, in world metres.
  int checked = 0;
  for (const std::string& l : Lines(out / "joint_centres.csv")) {
    if (l.rfind("frame", 0) == 0) continue;
    std::stringstream ss(l);
    std::string f, joint, x, y, z;
    std::getline(ss, f, ',');
    std::getline(ss, joint, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    std::getline(ss, z, ',');
    const int frame = std::stoi(f);
    if (!poses_.count(frame)) continue;
    const int j = body_.model.Find(joint);
    ASSERT_GE(j, 0) << joint;
    const Eigen::Vector3d p(std::stod(x), std::stod(y), std::stod(z));
    EXPECT_LT((p - poses_[frame][std::size_t(j)].translation()).norm(), 1e-4) << "frame " << frame << " " << joint;
    ++checked;
  }
  EXPECT_EQ(checked, 3 * body_.model.JointCount());
  // Fit status per frame.
  const std::vector<std::string> fit = Lines(out / "fit.csv");
  ASSERT_EQ(fit.size(), 6u);
  EXPECT_EQ(fit[1].substr(0, 4), "0,1,");
  EXPECT_EQ(fit[3].substr(0, 4), "2,0,");
  EXPECT_EQ(fit[5].substr(0, 4), "4,0,");
  const nlohmann::json used = nlohmann::json::parse(Slurp(out / "export_options.json"));
  EXPECT_EQ(used["template"], template_path_);  // found through tracking.json
}

TEST_F(TrackedSessionTest, ConfigFileSetsOptionsAndNamesAnUnknownOne) {
  const fs::path good = dir_ / "studio.toml";
  std::ofstream(good) << "# studio defaults\n[export]\nformats = [\"csv\"]\nout = \"" << (dir_ / "csv_only").string()
                      << "\"\n[carve]\nvoxel = 0.005\n";
  CommandRun r = Hullcap("export " + dir_.string() + " --config " + good.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "csv_only" / "joint_angles.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "csv_only" / "motion.bvh"));
  // The command line wins over the file.
  r = Hullcap("--config " + good.string() + " export " + dir_.string() + " --formats bvh --out " + (dir_ / "bvh").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "bvh" / "motion.bvh"));
  EXPECT_FALSE(fs::exists(dir_ / "bvh" / "joint_angles.csv"));

  const fs::path bad = dir_ / "typo.toml";
  std::ofstream(bad) << "[export]\nformat = [\"csv\"]\n";
  r = Hullcap("export " + dir_.string() + " --config " + bad.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("typo.toml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("'format'"), std::string::npos) << r.output;
  r = Hullcap("export " + dir_.string() + " --config " + (dir_ / "missing.toml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("missing.toml cannot be read"), std::string::npos) << r.output;
}

// A wrong command line is a refusal (exit 2) naming what is wrong; help stays 0.
TEST_F(TrackedSessionTest, WrongCommandLinesExitTwo) {
  CommandRun r = Hullcap("carve " + dir_.string() + " --voxle 0.01");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("voxle"), std::string::npos) << r.output;
  r = Hullcap("carve " + dir_.string() + " --voxel");
  EXPECT_EQ(r.code, 2) << r.output;
  r = Hullcap("carve " + dir_.string() + " --voxel ten");
  EXPECT_EQ(r.code, 2) << r.output;
  r = Hullcap("nosuchcommand");
  EXPECT_EQ(r.code, 2) << r.output;
  r = Hullcap("carve --help");
  EXPECT_EQ(r.code, 0) << r.output;
}

// Not enough disk (stood in for by HULLCAP_FREE_SPACE_BYTES): simulate and record refuse before
// writing anything, with exit 2 and a sentence naming the folder and the figures.
TEST(AppCommands, RefuseBeforeALongWriteThatCannotFit) {
  const fs::path out = fs::temp_directory_path() / ("hullcap_app_disk_" + std::to_string(::getpid()));
  fs::remove_all(out);
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "100000000", 1);
  CommandRun r = Hullcap("simulate --out " + (out / "sim").string() + " --frames 30");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("not enough free disk space for a simulated session of 30 frames"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "sim" / "frames"));
  r = Hullcap("record --simulated --out " + (out / "rec").string() + " --frames 300 --framesets 300 --quiet");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("not enough free disk space for a recording of 300 framesets"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "rec" / "cameras"));
  ::unsetenv("HULLCAP_FREE_SPACE_BYTES");
  fs::remove_all(out);
}

// --loop repeats the rendered frames until --framesets (or --seconds): more framesets than rendered
// frames. Without it the take ends after its frames; with --play it is refused.
TEST(AppCommands, RecordLoopRepeatsTheRenderedTake) {
  const fs::path out = fs::temp_directory_path() / ("hullcap_app_loop_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const auto written = [](const std::string& output) {
    const auto at = output.find(" framesets written");
    if (at == std::string::npos) return -1;
    const auto from = output.rfind(' ', at - 1);
    return std::stoi(output.substr(from + 1, at - from - 1));
  };
  CommandRun r = Hullcap("record --simulated --loop --frames 3 --framesets 12 --quiet --out " + (out / "loop").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("3 frames, repeated"), std::string::npos) << r.output;
  EXPECT_GT(written(r.output), 3) << r.output;  // 12 unless a frameset was dropped on a busy machine
  r = Hullcap("record --simulated --frames 3 --framesets 12 --quiet --out " + (out / "once").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_LE(written(r.output), 3) << r.output;
  r = Hullcap("record --simulated --loop --play " + out.string() + " --out " + (out / "play").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--loop repeats a rendered take"), std::string::npos) << r.output;
  fs::remove_all(out);
}

TEST_F(TrackedSessionTest, ReportRendersViewsPlotsAndFlaggedFrames) {
  const CommandRun r = Hullcap("report " + dir_.string() + " --size 160 --joints LeftArm,LeftForeArm,NoSuchJoint");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string html = Slurp(dir_ / "report" / "index.html");
  ASSERT_FALSE(html.empty());
  for (const char* section : {"Capture", "Keying", "Carving", "Tracking", "Joint angles over time"})
    EXPECT_NE(html.find(section), std::string::npos) << section;
  EXPECT_NE(html.find("only 120 hull points"), std::string::npos);  // the failed frame is listed
  EXPECT_NE(html.find("NoSuchJoint"), std::string::npos);  // a joint the template lacks is said
  EXPECT_NE(html.find("carve.json not found"), std::string::npos);  // what is missing is said
  // Every picture the page links exists and is a PNG.
  int images = 0;
  for (std::size_t at = html.find("src=\""); at != std::string::npos; at = html.find("src=\"", at + 5)) {
    const std::string name = html.substr(at + 5, html.find('"', at + 5) - at - 5);
    const std::string png = Slurp(dir_ / "report" / name);
    ASSERT_GT(png.size(), 8u) << name;
    EXPECT_EQ(png.substr(1, 3), "PNG") << name;
    ++images;
  }
  // Frames 0, 1 (middle of the tracked ones) and 3, three views each, the rig, the fit and two joints.
  EXPECT_GE(images, 3 * 3 + 1 + 1 + 2);
}

TEST_F(TrackedSessionTest, AnUntrackedSessionIsExplained) {
  fs::remove_all(dir_ / "tracking");
  for (const char* cmd : {"export ", "report "}) {
    const CommandRun r = Hullcap(cmd + dir_.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("run 'hullcap track'"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace hullcap
