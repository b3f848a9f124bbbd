// Does filtering bring the exported motion closer to the truth? Simulated performances (the
// simulator's performer rendered through eight 320 x 240 cameras, carved at 1 cm from the true
// silhouettes, tracked against a template built from the simulator's true joint centres) are exported
// by `hullcap export --filter`, and the joint centres of joint_centres.csv (raw) and
// joint_centres_filtered.csv are compared with the simulator's ground truth, in cm per joint.
// The cutoff is chosen on one motion (gestures) and judged on another (walking in place), so the
// figure is not one the cutoff was fitted to.
#include "carve/hull_surface.h"
#include "carve/session_carver.h"
#include "icp/track_session.h"
#include "icp/tracking_accuracy.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "sim/occupancy.h"
#include "sim/simulate.h"
#include "skeleton/template_io.h"
#include "tests/bench/icp_bench_support.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hullcap {
namespace {
namespace fs = std::filesystem;

int Hullcap(const std::string& args, std::string* output) {
  const std::string cmd = std::string(HULLCAP_EXE) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) *output += buf;
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// frame -> joint -> position, from a `frame,joint,x,y,z` file.
using Centres = std::map<int, std::map<std::string, Eigen::Vector3d>>;
Centres ReadCentres(const fs::path& path) {
  Centres out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f, joint, x, y, z;
    std::getline(ss, f, ',');
    std::getline(ss, joint, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    std::getline(ss, z, ',');
    if (x.empty()) continue;
    out[std::stoi(f)][joint] = Eigen::Vector3d(std::stod(x), std::stod(y), std::stod(z));
  }
  return out;
}

struct JointError {
  std::map<std::string, double> cm;  // mean distance to the truth per joint
  double mean_cm = 0;                // over every joint and frame
  int frames = 0;
};

// Over the frames that the tracker fitted (`valid`), the joints that have truth.
JointError Compare(const Centres& estimate, const TruthJoints& truth, const std::set<int>& valid) {
  JointError e;
  std::map<std::string, int> n;
  int total = 0;
  for (int f : valid) {
    const auto est = estimate.find(f);
    const auto tru = truth.find(f);
    if (est == estimate.end() || tru == truth.end()) continue;
    ++e.frames;
    for (const auto& [joint, p] : est->second) {
      const auto t = tru->second.find(joint);
      if (t == tru->second.end()) continue;
      const double d = 100.0 * (p - t->second).norm();
      e.cm[joint] += d;
      ++n[joint];
      e.mean_cm += d;
      ++total;
    }
  }
  for (auto& [joint, v] : e.cm) v /= n[joint];
  if (total) e.mean_cm /= total;
  return e;
}

class FilterAccuracyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("hullcap_filter_accuracy_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    // The template: the simulator's true joint centres in the scan pose, its true hull's surface.
    *template_path_ = (*dir_ / "template.json").string();
    SaveTemplate(bench::DefaultScanTruthTemplate(), *template_path_);
  }
  static void TearDownTestSuite() {
    if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(*dir_);
    delete dir_;
  }

  // Simulates, carves and tracks `frames` frames of a motion; returns the session folder.
  static std::string Performance(sim::Motion motion, int first_frame, int frames) {
    RingRigOptions ro;
    ro.width = 320;
    ro.height = 240;
    ro.cameras_per_ring = 4;
    ro.name = "ring8_320x240";
    sim::SimulateOptions so;
    so.out_dir = (*dir_ / sim::MotionName(motion)).string();
    so.rig = MakeRingRig(ro);
    so.motion = motion;
    so.first_frame = first_frame;
    so.frame_count = frames;
    so.fps = 30.0;
    so.clean_plate_frames = 0;
    so.truth_voxel_size = 0;  // no true occupancy: the joints are the truth here
    sim::Simulate(so);
    // The true silhouettes stand in for the keyer's: the hull's errors are those of eight views and
    // 1 cm voxels, the tracker's those of fitting them.
    fs::copy(fs::path(so.out_dir) / "ground_truth" / "silhouettes", fs::path(so.out_dir) / "silhouettes",
             fs::copy_options::recursive);
    SessionCarveOptions co;
    co.carve.voxel_size = 0.01;
    co.write_ply = false;
    CarveSession(so.out_dir, co);
    TrackSession(so.out_dir, *template_path_, TrackOptions{});
    return so.out_dir;
  }

  struct Figures {
    JointError raw, filtered;
  };
  // `hullcap export --filter` at a cutoff, compared with the truth on the tracked frames.
  static Figures Export(const std::string& session, double cutoff_hz) {
    char name[64];
    std::snprintf(name, sizeof name, "export_%.1fHz", cutoff_hz);
    const fs::path out = fs::path(session) / name;
    std::string log;
    const int code = Hullcap("export " + session + " --formats csv --filter --filter-cutoff " +
                                 std::to_string(cutoff_hz) + " --out " + out.string(),
                             &log);
    EXPECT_EQ(code, 0) << log;
    std::set<int> valid;
    std::ifstream fit(out / "fit.csv");
    std::string line;
    std::getline(fit, line);
    while (std::getline(fit, line)) {  // frame,ok,reason,...
      const std::size_t comma = line.find(',');
      if (line.compare(comma, 3, ",1,") == 0) valid.insert(std::stoi(line));
    }
    const TruthJoints truth = LoadTruthJoints((fs::path(session) / "ground_truth" / "joints.csv").string());
    return {Compare(ReadCentres(out / "joint_centres.csv"), truth, valid),
            Compare(ReadCentres(out / "joint_centres_filtered.csv"), truth, valid)};
  }

  static void Print(const char* title, const Figures& f) {
    std::printf("%s: %d frames, joint-centre error raw %.2f cm, filtered %.2f cm\n", title, f.raw.frames,
                f.raw.mean_cm, f.filtered.mean_cm);
    for (const auto& [joint, cm] : f.raw.cm)
      std::printf("  %-14s raw %5.2f  filtered %5.2f cm\n", joint.c_str(), cm, f.filtered.cm.at(joint));
  }

  static fs::path* dir_;
  static std::string* template_path_;
};
fs::path* FilterAccuracyTest::dir_ = nullptr;
std::string* FilterAccuracyTest::template_path_ = new std::string;

TEST_F(FilterAccuracyTest, FilteredMotionIsCloserToTheTruthOnAMotionItWasNotTunedOn) {
  // Tuning: the cutoff with the smallest filtered error on the gestures.
  const std::string gestures = Performance(sim::Motion::kGestures, 30, 45);
  double best_cutoff = 0, best_cm = 1e9;
  Figures at_default;
  for (double hz : {3.0, 4.0, 6.0, 8.0, 10.0, 12.0}) {
    const Figures f = Export(gestures, hz);
    std::printf("gestures, cutoff %4.1f Hz: raw %.3f cm, filtered %.3f cm\n", hz, f.raw.mean_cm, f.filtered.mean_cm);
    if (f.filtered.mean_cm < best_cm) best_cm = f.filtered.mean_cm, best_cutoff = hz;
    if (hz == 6.0) at_default = f;
  }
  Print("gestures at the default 6 Hz", at_default);
  ASSERT_GE(at_default.raw.frames, 35) << "too few frames tracked to judge";
  EXPECT_LT(at_default.filtered.mean_cm, at_default.raw.mean_cm);

  // Judging: another motion at the cutoff picked on the gestures.
  const std::string walk = Performance(sim::Motion::kWalkInPlace, 30, 45);
  const Figures held_out = Export(walk, best_cutoff);
  char title[96];
  std::snprintf(title, sizeof title, "walk_in_place at the %.0f Hz picked on the gestures", best_cutoff);
  Print(title, held_out);
  ASSERT_GE(held_out.raw.frames, 35) << "too few frames tracked to judge";
  EXPECT_LT(held_out.filtered.mean_cm, held_out.raw.mean_cm);
  // No joint noticeably worse (the filter must not buy the mean with one limb).
  for (const auto& [joint, cm] : held_out.raw.cm) EXPECT_LT(held_out.filtered.cm.at(joint), cm + 0.3) << joint;
  RecordProperty("best_cutoff_hz", std::to_string(best_cutoff));
  RecordProperty("walk_raw_cm", std::to_string(held_out.raw.mean_cm));
  RecordProperty("walk_filtered_cm", std::to_string(held_out.filtered.mean_cm));
}

}  // namespace
}  // namespace hullcap
