// `hullcap live` with its window, as automation runs it: a tiny take played under a private Xvfb,
// a screenshot taken, and the picture checked: the skeleton drawn in its colour where the pose
// puts it (projected here with the window's own camera, from the JSON beside the picture), the
// camera grid with the silhouettes tinted, and a run with another body's template drawn failed.
#include "tests/live/live_take.h"
#include "tests/studio_app/command_run.h"
#include "studio_app/report/headless_display.h"
#include "tests/live/window_closer.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace hullcap {
namespace {
namespace fs = std::filesystem;

// The command with DISPLAY unset, so that it starts its own Xvfb (a fixed screen, no window popping
// up on a developer's desktop).
testing::CommandRun LiveWithWindow(const std::string& args) {
  return testing::RunCommand(std::string("env -u DISPLAY ") + HULLCAP_EXE + " live " + args);
}

Eigen::Vector3d Vec(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

// VTK's perspective camera (vertical view angle, no shear) mapping world points into the pixels of
// a viewport (x0, y0 top left, x1, y1 exclusive).
struct ViewProjection {
  Eigen::Vector3d eye, forward, right, up;
  double focal_px = 0, cx = 0, cy = 0;
  explicit ViewProjection(const nlohmann::json& shot) {
    const nlohmann::json& cam = shot.at("camera");
    eye = Vec(cam.at("position"));
    forward = (Vec(cam.at("focal_point")) - eye).normalized();
    right = forward.cross(Vec(cam.at("view_up"))).normalized();
    up = right.cross(forward);
    const nlohmann::json& vp = shot.at("viewports").at("scene");
    const double x0 = vp.at(0), y0 = vp.at(1), x1 = vp.at(2), y1 = vp.at(3);
    focal_px = 0.5 * (y1 - y0) / std::tan(0.5 * cam.at("view_angle_deg").get<double>() * M_PI / 180.0);
    cx = 0.5 * (x0 + x1);
    cy = 0.5 * (y0 + y1);
  }
  cv::Point2d operator()(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d v = p - eye;
    const double z = v.dot(forward);
    return {cx + focal_px * v.dot(right) / z, cy - focal_px * v.dot(up) / z};
  }
};

bool Greenish(const cv::Vec3b& bgr) { return bgr[1] > 100 && bgr[1] > bgr[2] + 50 && bgr[1] > bgr[0] + 40; }
bool Reddish(const cv::Vec3b& bgr) { return bgr[2] > 110 && bgr[2] > bgr[1] + 60 && bgr[2] > bgr[0] + 60; }
bool Magentaish(const cv::Vec3b& bgr) {
  return bgr[2] > 120 && bgr[0] > 120 && int(bgr[1]) + 60 < std::min(bgr[0], bgr[2]);
}

cv::Rect Viewport(const nlohmann::json& shot, const char* name) {
  const nlohmann::json& v = shot.at("viewports").at(name);
  return cv::Rect(cv::Point(v.at(0).get<int>(), v.at(1).get<int>()), cv::Point(v.at(2).get<int>(), v.at(3).get<int>()));
}

int CountIn(const cv::Mat& img, const cv::Rect& r, bool (*is)(const cv::Vec3b&)) {
  int n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) n += is(img.at<cv::Vec3b>(y, x));
  return n;
}

bool AnyNear(const cv::Mat& img, cv::Point2d p, int radius, bool (*is)(const cv::Vec3b&)) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = int(std::lround(p.x)) + dx, y = int(std::lround(p.y)) + dy;
      if (x >= 0 && y >= 0 && x < img.cols && y < img.rows && is(img.at<cv::Vec3b>(y, x))) return true;
    }
  return false;
}

struct SkeletonCheck {
  int samples = 0, drawn = 0;  // points along the bones, and those with the colour within 4 px
  int coloured = 0, near_bones = 0;  // pixels of the colour in the 3D view, and those near a bone
};
// Samples each bone at a quarter, half and three quarters of its length (the joints' spheres cover
// the ends), and every pixel of the colour in the 3D view against the projected bones.
SkeletonCheck CheckSkeleton(const cv::Mat& img, const nlohmann::json& shot, bool (*is)(const cv::Vec3b&)) {
  const ViewProjection project(shot);
  SkeletonCheck c;
  std::vector<std::pair<cv::Point2d, cv::Point2d>> segments;
  for (const nlohmann::json& b : shot.at("bones")) {
    const Eigen::Vector3d a = Vec(b.at(0)), e = Vec(b.at(1));
    segments.emplace_back(project(a), project(e));
    if ((e - a).norm() < 0.06) continue;  // too short to show past its joints
    for (double t : {0.25, 0.5, 0.75}) {
      ++c.samples;
      c.drawn += AnyNear(img, project(a + t * (e - a)), 4, is);
    }
  }
  const cv::Rect scene = Viewport(shot, "scene");
  for (int y = scene.y; y < scene.y + scene.height; ++y)
    for (int x = scene.x; x < scene.x + scene.width; ++x) {
      if (!is(img.at<cv::Vec3b>(y, x))) continue;
      ++c.coloured;
      const Eigen::Vector2d q(x, y);
      for (const auto& s : segments) {
        const Eigen::Vector2d a(s.first.x, s.first.y), e(s.second.x, s.second.y);
        const double t = std::clamp((q - a).dot(e - a) / std::max(1e-9, (e - a).squaredNorm()), 0.0, 1.0);
        if ((a + t * (e - a) - q).norm() < 25) {  // a tube's radius and a joint's at this distance, and some
          ++c.near_bones;
          break;
        }
      }
    }
  return c;
}

TEST(LiveWindowTest, TheScreenshotShowsTheSkeletonAndTheTintedCameras) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_window_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 2);
  const std::string shot = (dir / "shot.png").string(), stats = (dir / "stats.json").string();
  const testing::CommandRun run =
      LiveWithWindow("--play " + take.session_dir + " --template " + take.template_path +
                     " --duration 3 --fps 10 --wait --progress 0 --screenshot " + shot +
                     " --screenshot-after 4 --stats " + stats);
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("wrote " + shot), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("processed frames shown"), std::string::npos) << run.output;
  const nlohmann::json figures = nlohmann::json::parse(testing::Slurp(stats));  // the stats still written
  EXPECT_EQ(figures.at("frames_processed").get<int>(), figures.at("frames_in").get<int>());  // --wait

  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot << "\n" << run.output;
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(shot + ".json"));
  EXPECT_EQ(j.at("format"), "hullcap-live-screenshot/1");
  ASSERT_EQ(img.cols, j.at("size").at(0).get<int>());
  ASSERT_EQ(img.rows, j.at("size").at(1).get<int>());
  EXPECT_FALSE(j.at("flagged").get<bool>()) << j.dump();  // the take's own body fits
  EXPECT_TRUE(j.at("pose_of_frame").get<bool>());
  EXPECT_GT(j.at("hull_points").get<int>(), 1000);
  ASSERT_GE(j.at("bones").size(), 15u);
  for (const nlohmann::json& b : j.at("bones"))  // a person standing in the studio
    for (const nlohmann::json& p : b) EXPECT_TRUE(Vec(p).z() > -0.2 && Vec(p).z() < 2.3) << b.dump();

  // The bones are drawn in the bone colour where the pose projects, and nowhere else.
  const SkeletonCheck ok = CheckSkeleton(img, j, Greenish);
  EXPECT_GT(ok.samples, 30);
  EXPECT_GE(ok.drawn, 0.8 * ok.samples) << ok.drawn << " of " << ok.samples << " bone samples drawn";
  EXPECT_GT(ok.coloured, 300);
  EXPECT_GE(ok.near_bones, 0.97 * ok.coloured) << ok.near_bones << " of " << ok.coloured;
  EXPECT_LT(CheckSkeleton(img, j, Reddish).coloured, 20);  // not failed

  // The camera grid: the images with the silhouettes tinted (8 cameras, a person in each).
  const cv::Rect cameras = Viewport(j, "cameras");
  EXPECT_GT(CountIn(img, cameras, Magentaish), 8 * 150);
  EXPECT_LT(CountIn(img, Viewport(j, "scene"), Magentaish), 50);
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

// Another body's template does not fit the take: the frames are flagged and the skeleton is drawn
// in the failed colour.
TEST(LiveWindowTest, AFlaggedFrameIsDrawnFailed) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_window_failed_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 2);
  const std::string other = testing::MakeOtherBodyTemplate(dir / "other_template.json");
  const std::string shot = (dir / "failed.png").string(), stats = (dir / "stats.json").string();
  const testing::CommandRun run =
      LiveWithWindow("--play " + take.session_dir + " --template " + other +
                     " --duration 2 --fps 10 --from-template --progress 0 --screenshot " + shot +
                     " --screenshot-after 1 --stats " + stats);
  ASSERT_EQ(run.code, 0) << run.output;
  const nlohmann::json figures = nlohmann::json::parse(testing::Slurp(stats));
  EXPECT_EQ(figures.at("frames_flagged").get<int>(), figures.at("frames_processed").get<int>()) << figures.dump();

  const cv::Mat img = cv::imread(shot, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot << "\n" << run.output;
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(shot + ".json"));
  EXPECT_TRUE(j.at("flagged").get<bool>()) << j.dump();
  EXPECT_EQ(j.at("skeleton_colour"), "failed");
  // The status line says why, the whole reason (a fit's ends with the worst segment), wrapped.
  const std::string status_text = j.at("status_text").get<std::string>();
  EXPECT_NE(status_text.find("FLAGGED"), std::string::npos) << status_text;
  EXPECT_NE(status_text.find("matched the hull"), std::string::npos) << status_text;
  EXPECT_EQ(status_text.find("..."), std::string::npos) << status_text;
  ASSERT_FALSE(j.at("bones").empty()) << "no pose drawn";
  const SkeletonCheck failed = CheckSkeleton(img, j, Reddish);
  EXPECT_GE(failed.drawn, 0.8 * failed.samples) << failed.drawn << " of " << failed.samples;
  EXPECT_GT(failed.coloured, 300);
  EXPECT_LT(CheckSkeleton(img, j, Greenish).coloured, 20);  // nothing drawn as fitted
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

// Closing the window stops the run early and cleanly: the source stops, the frames in flight are
// finished, the figures printed and written.
TEST(LiveWindowTest, ClosingTheWindowStopsTheRunAndWritesTheFigures) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_window_close_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 2);
  report::EnsureDisplay();  // a private Xvfb unless DISPLAY is set; the command inherits DISPLAY
  const std::string stats = (dir / "stats.json").string();
  bool closed = false;
  std::thread closer([&closed] { closed = testing::CloseWindowLater("hullcap live", 120, 3); });
  const testing::CommandRun run = testing::RunCommand(std::string(HULLCAP_EXE) + " live --play " + take.session_dir +
                                                      " --template " + take.template_path +
                                                      " --duration 120 --fps 10 --progress 0 --stats " + stats);
  closer.join();
  ASSERT_TRUE(closed) << "the window never appeared\n" << run.output;
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("the window was closed"), std::string::npos) << run.output;
  const nlohmann::json j = nlohmann::json::parse(testing::Slurp(stats));
  EXPECT_LT(j.at("duration_s").get<double>(), 60) << j.dump();  // not the 120 s asked for
  EXPECT_GT(j.at("frames_processed").get<int>(), 0);
  EXPECT_EQ(j.at("frames_in").get<int>(), j.at("frames_processed").get<int>() + j.at("frames_dropped").get<int>());
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

// Without a display and without --screenshot there is nobody to show the window to: the command
// says how to run instead of failing obscurely; --screenshot with --no-window is refused.
TEST(LiveWindowTest, WithoutADisplayTheCommandSaysWhatToDo) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_live_window_nodisplay_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const testing::LiveTake take = testing::MakeLiveTake(dir, 1);
  const std::string common = "--play " + take.session_dir + " --template " + take.template_path + " --duration 1";
  const testing::CommandRun run = LiveWithWindow(common);
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.output.find("--no-window"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("DISPLAY"), std::string::npos) << run.output;
  const testing::CommandRun both = LiveWithWindow(common + " --no-window --screenshot " + (dir / "x.png").string());
  EXPECT_NE(both.code, 0);
  EXPECT_NE(both.output.find("--screenshot"), std::string::npos) << both.output;
  if (!std::getenv("HULLCAP_KEEP_TEST_FILES")) fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap
