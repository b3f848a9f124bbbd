// hullcap export's biomechanics side run as an operator runs it: C3D, TRC and MOT beside BVH, CSV
// and JSON, the filtered copies with --filter (gaps bridged or kept), and bad option values refused
// naming the option. The session: a synthetic body moving smoothly for 40 frames at 30 fps, frame 10
// failed, frame 39 never tracked.
#include "icp/tracking_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"
#include "skeleton/template_io.h"

#include "command_run.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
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

std::vector<std::string> Tabs(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == '\t') out.emplace_back();
    else if (c != '\r') out.back().push_back(c);
  }
  return out;
}

class BiomechCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hullcap_biomech_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = kFrames;
    info.fps = 30;
    SessionWriter writer(dir_.string(), info, MakeRingRig(RingRigOptions{}));
    writer.Finish();
    SaveTemplate(MakeSyntheticTemplate(body_), (dir_ / "template.json").string());
    // Smooth motion: the angles go from one random pose to another.
    std::mt19937 rng(5);
    const BodyPose a = RandomPose(body_, RandomPoseOptions{}, rng), b = RandomPose(body_, RandomPoseOptions{}, rng);
    std::vector<TrackedFrame> frames;
    fs::create_directories(dir_ / "tracking");
    for (int f = 0; f < kFrames - 1; ++f) {
      TrackedFrame t;
      t.frame = f;
      if (f == 10) {
        t.fit.status = FitStatus::kFailed;
        t.fit.reason = "frame 10: only 120 hull points";
      } else {
        const double s = 0.5 - 0.5 * std::cos(3.14159265358979 * f / (kFrames - 1));
        BodyPose p = a;
        p.root_position = (1 - s) * a.root_position + s * b.root_position;
        for (std::size_t j = 0; j < p.angles.size(); ++j) p.angles[j] = (1 - s) * a.angles[j] + s * b.angles[j];
        t.fit.status = FitStatus::kOk;
        t.fit.pose = p;
        t.fit.world_from_joint = ForwardKinematics(body_.model, p);
        t.fit.inlier_ratio = 0.95;
        t.fit.residual_rms = 0.004;
      }
      char name[32];
      std::snprintf(name, sizeof name, "%06d.json", f);
      SaveTrackedFrame(body_.model, t, (dir_ / "tracking" / name).string());
      frames.push_back(t);
    }
    TrackingRunInfo run;
    run.session = dir_.string();
    run.template_path = (dir_ / "template.json").string();
    run.fps = 30;
    WriteTrackingSummary(body_.model, frames, run, (dir_ / "tracking").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  static constexpr int kFrames = 40;
  SyntheticBody body_ = MakeSyntheticBody();
  fs::path dir_;
};

// Frame rows of a TRC: after the five header lines.
std::vector<std::vector<std::string>> TrcRows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  const std::vector<std::string> lines = Lines(p);
  for (std::size_t i = 5; i < lines.size(); ++i)
    if (!lines[i].empty()) rows.push_back(Tabs(lines[i]));
  return rows;
}

TEST_F(BiomechCliTest, EveryFormatRawAndFilteredSideBySide) {
  const fs::path out = dir_ / "export";
  const CommandRun r = Hullcap("export " + dir_.string() + " --formats bvh,c3d,trc,mot,csv,json --filter");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("filtered"), std::string::npos) << r.output;
  for (const char* f : {"motion.bvh", "motion.c3d", "motion.trc", "motion.mot", "motion.json", "joint_centres.csv",
                        "motion_filtered.bvh", "motion_filtered.c3d", "motion_filtered.trc", "motion_filtered.mot",
                        "motion_filtered.json", "joint_centres_filtered.csv", "joint_angles_filtered.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // C3D header: key 0x50, float data (negative scale), 30 Hz, frames 1..40.
  for (const char* f : {"motion.c3d", "motion_filtered.c3d"}) {
    const std::string c3d = Slurp(out / f);
    ASSERT_GE(c3d.size(), 1024u) << f;
    EXPECT_EQ(std::uint8_t(c3d[1]), 0x50);
    auto u16 = [&](int word) { return int(std::uint8_t(c3d[2 * word]) | (std::uint8_t(c3d[2 * word + 1]) << 8)); };
    auto f32 = [&](int word) {
      float v;
      std::memcpy(&v, c3d.data() + 2 * word, 4);
      return v;
    };
    EXPECT_EQ(u16(3), 1);
    EXPECT_EQ(u16(4), kFrames);
    EXPECT_LT(f32(6), 0.0f);
    EXPECT_FLOAT_EQ(f32(10), 30.0f);
  }
  // TRC and MOT: one row per session frame at the session's rate.
  const std::vector<std::string> trc = Lines(out / "motion.trc");
  ASSERT_GE(trc.size(), 3u);
  const auto keys = Tabs(trc[1]), values = Tabs(trc[2]);
  ASSERT_EQ(keys.size(), values.size());
  std::map<std::string, std::string> header;
  for (std::size_t i = 0; i < keys.size(); ++i) header[keys[i]] = values[i];
  EXPECT_EQ(std::stoi(header["NumFrames"]), kFrames);
  EXPECT_DOUBLE_EQ(std::stod(header["DataRate"]), 30.0);
  EXPECT_EQ(header["Units"], "m");
  EXPECT_EQ(TrcRows(out / "motion.trc").size(), std::size_t(kFrames));
  // Markers: a centre per joint, the 22 HALPE_26 keypoints the skeleton places, 3 per segment.
  const int joints = body_.model.JointCount();
  EXPECT_EQ(std::stoi(header["NumMarkers"]), joints + 22 + 3 * joints);
  EXPECT_NE(Slurp(out / "motion.mot").find("nRows=40\n"), std::string::npos);
  int dofs = 0;
  for (int j = 0; j < joints; ++j) dofs += body_.model.DofCount(j);
  EXPECT_NE(Slurp(out / "motion.mot").find("nColumns=" + std::to_string(4 + dofs) + "\n"), std::string::npos);
  EXPECT_NE(Slurp(out / "motion_filtered.mot").find("inDegrees=yes\n"), std::string::npos);

  // Raw: the failed frame and the untracked one are missing markers. Filtered with gaps bridged:
  // frame 10 is filled in; frame 39 (after the last pose, nothing to bridge to) stays missing.
  const auto raw = TrcRows(out / "motion.trc"), filtered = TrcRows(out / "motion_filtered.trc");
  ASSERT_EQ(filtered.size(), std::size_t(kFrames));
  EXPECT_TRUE(raw[10][2].empty());
  EXPECT_TRUE(raw[39][2].empty());
  EXPECT_FALSE(filtered[10][2].empty());
  EXPECT_TRUE(filtered[39][2].empty());
  // The bridged frame says so in motion_filtered.json; motion.json keeps the failure.
  const std::string raw_json = Slurp(out / "motion.json"), filtered_json = Slurp(out / "motion_filtered.json");
  EXPECT_NE(raw_json.find("fit failed: frame 10: only 120 hull points"), std::string::npos);
  EXPECT_NE(filtered_json.find("bridged: fit failed: frame 10: only 120 hull points"), std::string::npos);
  // The filtered motion stays near the raw one (a slow motion: the filter passes it).
  for (int f : {5, 20, 30})
    for (int k = 2; k < 5; ++k) EXPECT_NEAR(std::stod(filtered[std::size_t(f)][std::size_t(k)]), std::stod(raw[std::size_t(f)][std::size_t(k)]), 0.005) << f;
}

TEST_F(BiomechCliTest, GapsKeptStayMissingInTheFilteredFiles) {
  const fs::path out = dir_ / "keep";
  const CommandRun r = Hullcap("export " + dir_.string() + " --formats trc,c3d --filter --gaps keep --filter-cutoff 4 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "motion.bvh"));
  const auto filtered = TrcRows(out / "motion_filtered.trc");
  ASSERT_EQ(filtered.size(), std::size_t(kFrames));
  EXPECT_TRUE(filtered[10][2].empty());
  EXPECT_FALSE(filtered[11][2].empty());
  const std::string used = Slurp(out / "export_options.json");
  EXPECT_NE(used.find("\"filter_gaps\": \"keep\""), std::string::npos) << used;
  EXPECT_NE(used.find("\"filter_cutoff_hz\": 4"), std::string::npos) << used;
}

TEST_F(BiomechCliTest, BadValuesAreRefusedNamingTheOption) {
  struct Case {
    std::string args, option;
  };
  for (const Case& c : {Case{"--formats bvh,fbz", "--formats"}, Case{"--filter --filter-cutoff 15", "--filter-cutoff"},
                        Case{"--filter --filter-cutoff -2", "--filter-cutoff"}, Case{"--filter --filter-cutoff six", "--filter-cutoff"},
                        Case{"--filter --gaps fill", "--gaps"}, Case{"--filter --max-bridge -1", "--max-bridge"},
                        Case{"--filter --spike-deg 200", "--spike-deg"}, Case{"--filter --spike-m -0.1", "--spike-m"}}) {
    const CommandRun r = Hullcap("export " + dir_.string() + " " + c.args + " --out " + (dir_ / "refused").string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.option), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "refused" / "motion_filtered.trc")) << c.args;
  }
}

}  // namespace
}  // namespace hullcap
