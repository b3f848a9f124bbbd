// The run-length clean-up against a second implementation built on cv::connectedComponentsWithStats.
#include "capture/keying/mask_cleanup.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>

namespace hullcap::keying {
namespace {

// Reference: drop small 8-connected components, then fill small 4-connected background components
// that do not touch the border.
cv::Mat ReferenceCleanup(const cv::Mat& raw, const CleanupOptions& o) {
  const double area = double(raw.total());
  cv::Mat fg = raw != 0, labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8, CV_32S);
  int largest = 0;
  for (int i = 1; i < n; ++i) largest = std::max(largest, stats.at<int>(i, cv::CC_STAT_AREA));
  const long keep_min = std::max<long>({1, long(o.min_component_fraction * area), long(o.min_component_of_largest * largest)});
  cv::Mat kept = cv::Mat::zeros(raw.size(), CV_8UC1);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && stats.at<int>(l, cv::CC_STAT_AREA) >= keep_min) kept.at<std::uint8_t>(y, x) = 255;
    }
  cv::Mat bg = kept == 0;
  const int nb = cv::connectedComponentsWithStats(bg, labels, stats, centroids, 4, CV_32S);
  const long max_hole = long(o.max_hole_fraction * area);
  cv::Mat out = kept.clone();
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l <= 0 || l >= nb) continue;
      const int* s = stats.ptr<int>(l);
      const bool border = s[cv::CC_STAT_LEFT] == 0 || s[cv::CC_STAT_TOP] == 0 ||
                          s[cv::CC_STAT_LEFT] + s[cv::CC_STAT_WIDTH] == raw.cols ||
                          s[cv::CC_STAT_TOP] + s[cv::CC_STAT_HEIGHT] == raw.rows;
      if (!border && s[cv::CC_STAT_AREA] <= max_hole) out.at<std::uint8_t>(y, x) = 255;
    }
  return out;
}

cv::Mat RandomBlobs(int w, int h, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> X(0, w - 1), Y(0, h - 1), R(1, 25), N(0, 6);
  cv::Mat m = cv::Mat::zeros(h, w, CV_8UC1);
  for (int i = 0, n = 3 + N(rng); i < n; ++i) cv::circle(m, {X(rng), Y(rng)}, R(rng), 255, cv::FILLED);
  for (int i = 0, n = N(rng); i < n; ++i) cv::circle(m, {X(rng), Y(rng)}, R(rng) / 2, 0, cv::FILLED);  // holes
  for (int i = 0; i < 300; ++i) m.at<std::uint8_t>(Y(rng), X(rng)) = std::uint8_t(rng() & 1 ? 255 : 0);  // speckle
  // A diagonal chain: connected only with 8-connectivity.
  const int x0 = X(rng) / 2, y0 = Y(rng) / 2;
  for (int k = 0; k < 20 && x0 + k < w && y0 + k < h; ++k) m.at<std::uint8_t>(y0 + k, x0 + k) = 255;
  return m;
}

TEST(MaskCleanup, AgreesWithOpenCvComponents) {
  CleanupOptions o;
  o.min_component_fraction = 0.002;
  o.min_component_of_largest = 0.05;
  o.max_hole_fraction = 0.003;
  CleanupScratch scratch;
  long total_removed = 0, total_filled = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    const int w = 61 + int(seed % 7) * 23, h = 47 + int(seed % 5) * 19;  // odd widths exercise the word loops
    const cv::Mat raw = RandomBlobs(w, h, seed);
    cv::Mat out;
    const CleanupStats st = CleanupMask(raw, o, &out, &scratch);
    const cv::Mat expected = ReferenceCleanup(raw, o);
    ASSERT_EQ(cv::countNonZero(out != expected), 0) << "seed " << seed;
    EXPECT_EQ(st.foreground_pixels, cv::countNonZero(out));
    EXPECT_EQ(st.raw_foreground_pixels, cv::countNonZero(raw));
    EXPECT_EQ(st.foreground_pixels, st.raw_foreground_pixels - st.pixels_removed + st.pixels_filled);
    total_removed += st.pixels_removed;
    total_filled += st.pixels_filled;
  }
  EXPECT_GT(total_removed, 0);  // the cases did exercise both rules
  EXPECT_GT(total_filled, 0);
}

TEST(MaskCleanup, InPlaceGivesTheSameResult) {
  CleanupOptions o;
  const cv::Mat raw = RandomBlobs(200, 150, 7);
  cv::Mat a, b = raw.clone();
  CleanupMask(raw, o, &a);
  CleanupMask(b, o, &b);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
}

TEST(MaskCleanup, HoleTouchingTheBorderStaysOpen) {
  cv::Mat m = cv::Mat::zeros(100, 100, CV_8UC1);
  cv::rectangle(m, {0, 20}, {60, 80}, 255, cv::FILLED);
  cv::rectangle(m, {0, 40}, {10, 50}, 0, cv::FILLED);   // notch open to the left border
  cv::rectangle(m, {30, 40}, {35, 45}, 0, cv::FILLED);  // enclosed hole
  CleanupOptions o;
  o.max_hole_fraction = 0.01;
  cv::Mat out;
  const CleanupStats st = CleanupMask(m, o, &out);
  EXPECT_EQ(st.holes_filled, 1);
  EXPECT_EQ(out.at<std::uint8_t>(45, 5), 0);
  EXPECT_EQ(out.at<std::uint8_t>(42, 32), 255);
  EXPECT_TRUE(st.touches_border);
}

TEST(MaskCleanup, OpeningRemovesThinLines) {
  cv::Mat m = cv::Mat::zeros(120, 120, CV_8UC1);
  cv::rectangle(m, {30, 30}, {90, 90}, 255, cv::FILLED);
  cv::line(m, {0, 10}, {119, 10}, 255, 1);
  CleanupOptions o;
  o.open_radius = 1;
  o.min_component_fraction = 0;
  o.min_component_of_largest = 0;
  cv::Mat out;
  const CleanupStats st = CleanupMask(m, o, &out);
  EXPECT_EQ(st.components_kept, 1);
  EXPECT_EQ(cv::countNonZero(out.row(10)), 0);
  EXPECT_EQ(out.at<std::uint8_t>(60, 60), 255);
  EXPECT_FALSE(st.touches_border);
}

TEST(MaskCleanup, TrimapBandFollowsTheOutline) {
  cv::Mat m = cv::Mat::zeros(80, 80, CV_8UC1);
  cv::circle(m, {40, 40}, 20, 255, cv::FILLED);
  const cv::Mat t = MakeTrimap(m, 3);
  cv::Mat dist_in, dist_out;
  cv::distanceTransform(m, dist_in, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(~m, dist_out, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 80; ++x) {
      const std::uint8_t v = t.at<std::uint8_t>(y, x);
      const float din = dist_in.at<float>(y, x), dout = dist_out.at<float>(y, x);
      if (din > 4.5f) EXPECT_EQ(v, 255) << x << "," << y;
      if (dout > 4.5f) EXPECT_EQ(v, 0) << x << "," << y;
      if ((din > 0 && din <= 2.5f) || (dout > 0 && dout <= 2.5f)) EXPECT_EQ(v, 128) << x << "," << y;
    }
}

}  // namespace
}  // namespace hullcap::keying
