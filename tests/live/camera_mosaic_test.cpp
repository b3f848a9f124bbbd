// The live window's camera grid (studio_app/live_window/camera_mosaic.h): tiles in rig order, the
// silhouette tinted, a camera without an image dark.
#include "studio_app/live_window/camera_mosaic.h"

#include <gtest/gtest.h>

namespace hullcap::app {
namespace {

TEST(CameraMosaicTest, TilesTheCamerasAndTintsTheSilhouettes) {
  // Three grey cameras 320x240; the first with a silhouette over its left half, the third missing.
  std::vector<cv::Mat> images(3, cv::Mat(240, 320, CV_8UC3, cv::Scalar(100, 100, 100)));
  images[2] = cv::Mat();
  cv::Mat mask(240, 320, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 160, 240)).setTo(255);
  CameraMosaicOptions o;
  o.tile_width = 80;
  o.columns = 2;
  o.tint = 0.5;
  ASSERT_EQ(o.Check(), "");
  const cv::Mat m = ComposeCameraMosaic(images, {mask, cv::Mat()}, o);
  ASSERT_EQ(m.type(), CV_8UC3);
  EXPECT_EQ(m.cols, 160);
  EXPECT_EQ(m.rows, 120);  // two rows of 80x60

  const cv::Vec3b tinted = m.at<cv::Vec3b>(30, 20);  // camera 0, inside the silhouette
  EXPECT_NEAR(tinted[0], 178, 2);                    // B: half grey, half 255
  EXPECT_NEAR(tinted[1], 50, 2);                     // G: half grey, half 0
  EXPECT_NEAR(tinted[2], 178, 2);                    // R
  const cv::Vec3b plain = m.at<cv::Vec3b>(30, 60);   // camera 0, background
  EXPECT_EQ(plain, cv::Vec3b(100, 100, 100));
  EXPECT_EQ(m.at<cv::Vec3b>(30, 100), cv::Vec3b(100, 100, 100));  // camera 1: no mask, untinted
  const cv::Vec3b dark = m.at<cv::Vec3b>(90, 20);    // camera 2: no image
  EXPECT_LT(dark[0] + dark[1] + dark[2], 100);
  EXPECT_TRUE(ComposeCameraMosaic({}, {}, o).empty());
  // By default as square a grid as the cameras make: 3 x 3 tiles for 8 cameras.
  o.columns = 0;
  const cv::Mat square = ComposeCameraMosaic(std::vector<cv::Mat>(8, images[0]), {}, o);
  EXPECT_EQ(square.cols, 3 * 80);
  EXPECT_EQ(square.rows, 3 * 60);
}

TEST(CameraMosaicTest, RejectsBadOptionsWithTheFieldNamed) {
  CameraMosaicOptions o;
  o.columns = -1;
  EXPECT_NE(o.Check().find("columns"), std::string::npos);
  o = {};
  o.tile_width = 4;
  EXPECT_NE(o.Check().find("tile_width"), std::string::npos);
  o = {};
  o.tint = 2;
  EXPECT_NE(o.Check().find("tint"), std::string::npos);
}

}  // namespace
}  // namespace hullcap::app
