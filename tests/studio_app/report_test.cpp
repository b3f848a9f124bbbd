#include "studio_app/report/html_report.h"
#include "studio_app/report/scene_renderer.h"

#include "rigs/ring_rig.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace hullcap::report {
namespace {

namespace fs = std::filesystem;

// A closed box mesh standing in for a hull.
SceneMesh Box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  SceneMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

TEST(Report, SceneRendersTheHullWhereItIs) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Scene scene;
  SceneMesh box = Box({-0.2f, -0.2f, 0.0f}, {0.2f, 0.2f, 1.8f});
  box.colour = {1.0, 0.0, 0.0};
  scene.meshes.push_back(box);
  scene.draw_floor = false;
  SceneView view;  // front, looking at (0, 0, 1)
  view.elevation_deg = 0;
  const std::string png = (dir / "front.png").string();
  RenderScenePng(scene, view, 320, 240, png);
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 320);
  // The box is centred: the image centre is reddish, a corner is the white background.
  const cv::Vec3b centre = img.at<cv::Vec3b>(120, 160);
  EXPECT_GT(centre[2], 100);
  EXPECT_LT(centre[1], 80);
  const cv::Vec3b corner = img.at<cv::Vec3b>(5, 5);
  EXPECT_GT(corner[0], 240);
  EXPECT_GT(corner[1], 240);
  fs::remove_all(dir);
}

TEST(Report, PlotAndHtmlAreWritten) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_plot_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) {
    x.push_back(i);
    y.push_back(30.0 * std::sin(i * 0.2));
  }
  WriteLinePlotPng("elbow", "frame", "degrees", x, {{"LeftForeArm", y}}, 400, 300, (dir / "plot.png").string());
  const cv::Mat img = cv::imread((dir / "plot.png").string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.rows, 300);
  cv::Scalar mean = cv::mean(img);
  EXPECT_LT(mean[0], 254.5);  // something was drawn on the white background

  HtmlPage page{"Session <a&b>", {{"Fit", {"all good"}, {{"t", {"joint", "error"}, {{"LeftArm", "1.0"}}}},
                                   {{"plot.png", "elbow"}}}}};
  WriteHtml(page, (dir / "index.html").string());
  const std::string html = RenderHtml(page);
  EXPECT_NE(html.find("Session &lt;a&amp;b&gt;"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"plot.png\">"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "index.html"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap::report
