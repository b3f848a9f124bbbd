#include "capture/keying/auto_tune.h"

#include "capture/keying/key_frame.h"
#include "common/input_error.h"
#include "tests/keying/synthetic_studio.h"

#include <gtest/gtest.h>

namespace hullcap::keying {
namespace {
using testing::RenderSyntheticCleanPlates;
using testing::RenderSyntheticView;
using testing::SyntheticStudioOptions;

// Share of an empty studio frame that a model keys as foreground before the clean-up.
double EmptyFrameFalsePositives(const SyntheticStudioOptions& so, const KeyerOptions& ko,
                                const std::vector<cv::Mat>& plates, int frames) {
  const KeyerModel m = KeyerModel::Build("c", so.width, so.height,
                                         ComputeCleanPlateStats("c", so.width, so.height, plates), ko);
  SyntheticStudioOptions empty = so;
  empty.figure = false;
  double fp = 0;
  for (int i = 0; i < frames; ++i) fp += KeyFrame(m, RenderSyntheticView(empty, 900 + i).image).raw_foreground_fraction;
  return fp / frames;
}

TEST(AutoTune, ThresholdFollowsTheNoiseInSigmas) {
  for (double noise : {1.0, 2.0, 5.0}) {
    SyntheticStudioOptions so;
    so.noise_sigma = noise;
    const auto plates = RenderSyntheticCleanPlates(so, 20, 3);
    const AutoTuneResult r = AutoTune("cam01", so.width, so.height, plates, {}, KeyerOptions());
    ASSERT_TRUE(r.tuned_threshold);
    // Gaussian noise: the threshold in sigmas hardly depends on the noise level ...
    EXPECT_GT(r.options.stat.threshold, 4.0) << noise;
    EXPECT_LT(r.options.stat.threshold, 9.0) << noise;
    // ... the measured plate noise does (the floor of 1.2 levels caps the low end).
    EXPECT_NEAR(r.plate_sigma_median, std::max(noise, 1.2), 0.35 * noise) << noise;
    // And on fresh empty frames the tuned threshold keeps false positives rare.
    EXPECT_LT(EmptyFrameFalsePositives(so, r.options, plates, 2), 1e-4) << noise;
    ASSERT_FALSE(r.notes.empty());
    EXPECT_NE(r.notes[0].find("cam01"), std::string::npos);
  }
}

TEST(AutoTune, ColourWindowFollowsTheScreen) {
  SyntheticStudioOptions so;
  so.screen_bgr = cv::Vec3f(190.0f, 125.0f, 15.0f);  // a cyan-ish blue, hue about 218 deg
  const auto plates = RenderSyntheticCleanPlates(so, 8, 4);
  const AutoTuneResult r = AutoTune("cam02", so.width, so.height, plates, {}, KeyerOptions());
  ASSERT_TRUE(r.tuned_chroma);
  const Hsv screen = BgrToHsv(190, 125, 15);
  EXPECT_LT(HueDistanceDeg(r.options.chroma.hue_centre_deg, screen.h_deg), 3.0);
  // Every pixel of the plate is screen-coloured under the tuned window.
  const CleanPlateStats stats = ComputeCleanPlateStats("cam02", so.width, so.height, plates);
  long inside = 0;
  for (int y = 0; y < so.height; ++y)
    for (int x = 0; x < so.width; ++x) {
      const cv::Vec3f m = stats.mean.at<cv::Vec3f>(y, x);
      inside += IsScreenColour(m[0], m[1], m[2], r.options.chroma);
    }
  EXPECT_GT(double(inside) / double(so.width * so.height), 0.999);
  // A light shirt and skin stay outside it.
  EXPECT_FALSE(IsScreenColour(205, 200, 196, r.options.chroma));
  EXPECT_FALSE(IsScreenColour(120, 150, 205, r.options.chroma));
}

TEST(AutoTune, NoisierFramesScaleSigma) {
  SyntheticStudioOptions quiet, noisy;
  quiet.noise_sigma = 1.5;
  noisy.noise_sigma = 4.0;  // the frames are noisier than the plates (gain raised after the plate)
  const auto plates = RenderSyntheticCleanPlates(quiet, 20, 5);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 3; ++i) frames.push_back(RenderSyntheticView(noisy, 60 + i).image);
  const AutoTuneResult plate_only = AutoTune("cam03", quiet.width, quiet.height, plates, {}, KeyerOptions());
  const AutoTuneResult with_frames = AutoTune("cam03", quiet.width, quiet.height, plates, frames, KeyerOptions());
  EXPECT_NEAR(with_frames.options.stat.noise_gain, 4.0 / 1.5, 0.4);
  EXPECT_DOUBLE_EQ(plate_only.options.stat.noise_gain, 1.0);
  bool said = false;
  for (const auto& n : with_frames.notes) said |= n.find("times as noisy") != std::string::npos;
  EXPECT_TRUE(said);
  // On empty frames as noisy as the performance the frame-tuned keyer stays quiet.
  EXPECT_LT(EmptyFrameFalsePositives(noisy, with_frames.options, plates, 2), 1e-4);
  // Frames as noisy as the plate change nothing.
  std::vector<cv::Mat> same;
  for (int i = 0; i < 3; ++i) same.push_back(RenderSyntheticView(quiet, 70 + i).image);
  EXPECT_DOUBLE_EQ(AutoTune("cam03", quiet.width, quiet.height, plates, same, KeyerOptions()).options.stat.noise_gain, 1.0);
}

TEST(AutoTune, FewPlatesKeepTheConfiguredThreshold) {
  SyntheticStudioOptions so;
  KeyerOptions base;
  base.stat.threshold = 7.5;
  const AutoTuneResult r = AutoTune("cam04", so.width, so.height, RenderSyntheticCleanPlates(so, 3, 6), {}, base);
  EXPECT_FALSE(r.tuned_threshold);
  EXPECT_DOUBLE_EQ(r.options.stat.threshold, 7.5);
  EXPECT_TRUE(r.tuned_chroma);
}

TEST(AutoTune, BadOptionsThrow) {
  AutoTuneOptions o;
  o.threshold_margin = 0.5;
  EXPECT_THROW(AutoTune("c", 10, 10, {}, {}, KeyerOptions(), o), InputError);
}

}  // namespace
}  // namespace hullcap::keying
