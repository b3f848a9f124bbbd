#include "capture/keying/key_frame.h"

#include "common/input_error.h"
#include "tests/keying/synthetic_studio.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <random>

namespace hullcap::keying {
namespace {
using testing::RenderSyntheticCleanPlates;
using testing::RenderSyntheticView;
using testing::ScoreMask;
using testing::SyntheticStudioOptions;

KeyerModel ModelFor(const SyntheticStudioOptions& so, const KeyerOptions& ko, int plates = 20) {
  const CleanPlateStats stats =
      ComputeCleanPlateStats("camS", so.width, so.height, RenderSyntheticCleanPlates(so, plates, 77));
  return KeyerModel::Build("camS", so.width, so.height, stats, ko);
}

TEST(Hsv, MatchesOpenCv) {
  std::mt19937 rng(3);
  cv::Mat bgr(64, 64, CV_32FC3);
  for (int i = 0; i < 64 * 64; ++i) {
    cv::Vec3f& p = bgr.at<cv::Vec3f>(i / 64, i % 64);
    for (int c = 0; c < 3; ++c) p[c] = float(rng() % 256);
  }
  cv::Mat hsv;
  cv::cvtColor(bgr / 255.0, hsv, cv::COLOR_BGR2HSV);  // float: H in degrees, S and V in 0..1
  for (int i = 0; i < 64 * 64; ++i) {
    const cv::Vec3f p = bgr.at<cv::Vec3f>(i / 64, i % 64), q = hsv.at<cv::Vec3f>(i / 64, i % 64);
    const Hsv h = BgrToHsv(p[0], p[1], p[2]);
    if (h.s > 0) {
      EXPECT_NEAR(HueDistanceDeg(h.h_deg, q[0]), 0.0, 0.01);
    }
    EXPECT_NEAR(h.s, q[1], 1e-5);
    EXPECT_NEAR(h.v, q[2], 1e-5);
  }
}

TEST(ChromaTable, AgreesWithExactHsvAwayFromTheBoundary) {
  ChromaKeyOptions o;
  const ChromaTable table(o);
  std::mt19937 rng(5);
  int disagree = 0, screen = 0;
  for (int i = 0; i < 200000; ++i) {
    const int b = rng() % 256, g = rng() % 256, r = rng() % 256;
    const bool exact = IsScreenColour(b, g, r, o);
    screen += exact;
    if (table.IsScreen(b, g, r) == exact) continue;
    ++disagree;
    // A disagreement is only allowed where the exact answer changes inside the colour's 4x4x4 cell.
    bool mixed = false;
    for (int corner = 0; corner < 8 && !mixed; ++corner) {
      const int cb = (b & ~3) + ((corner & 1) ? 3 : 0), cg = (g & ~3) + ((corner & 2) ? 3 : 0),
                cr = (r & ~3) + ((corner & 4) ? 3 : 0);
      mixed = IsScreenColour(cb, cg, cr, o) != exact;
    }
    EXPECT_TRUE(mixed) << b << " " << g << " " << r;
  }
  EXPECT_GT(screen, 1000);
  EXPECT_LT(disagree, 200000 / 50);
  EXPECT_TRUE(table.IsScreen(185, 75, 20));    // studio blue
  EXPECT_FALSE(table.IsScreen(200, 200, 196)); // light shirt
  EXPECT_FALSE(table.IsScreen(120, 150, 205)); // skin
}

TEST(KeyRows, IntegerKernelAgreesWithFloatReference) {
  SyntheticStudioOptions so;
  const KeyerOptions ko;
  const CleanPlateStats stats =
      ComputeCleanPlateStats("camS", so.width, so.height, RenderSyntheticCleanPlates(so, 20, 77));
  const KeyerModel model = KeyerModel::Build("camS", so.width, so.height, stats, ko);
  ASSERT_EQ(model.mode(), KeyerMode::kCombined);
  const cv::Mat sigma = EffectiveSigma(stats, ko.stat);
  std::mt19937 rng(11);
  for (int round = 0; round < 3; ++round) {
    cv::Mat image = RenderSyntheticView(so, 100 + round).image;
    if (round == 2)  // random colours everywhere: every rule and boundary gets exercised
      for (int i = 0; i < int(image.total()); ++i)
        image.at<cv::Vec3b>(i / image.cols, i % image.cols) = cv::Vec3b(rng() % 256, rng() % 256, rng() % 256);
    cv::Mat raw(so.height, so.width, CV_8UC1);
    KeyRows(model, image, 0, so.height, &raw);
    long disagree = 0, fg = 0;
    for (int y = 0; y < so.height; ++y)
      for (int x = 0; x < so.width; ++x) {
        const bool ref = ReferenceIsForeground(image.at<cv::Vec3b>(y, x), stats.mean.at<cv::Vec3f>(y, x),
                                               sigma.at<cv::Vec3f>(y, x), true, ko);
        fg += ref;
        disagree += ref != (raw.at<std::uint8_t>(y, x) == kRawForeground);
      }
    // Rounding of the integer thresholds moves only pixels that sit on a decision boundary.
    EXPECT_LT(double(disagree) / double(image.total()), 0.002) << "round " << round << ": " << disagree;
    EXPECT_GT(fg, 1000);
  }
}

TEST(KeyFrame, SyntheticStudioWithShadowSpillAndNavy) {
  SyntheticStudioOptions so;
  const KeyerModel model = ModelFor(so, KeyerOptions());
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    so.figure_x = 0.3 + 0.2 * double(seed);
    const auto view = RenderSyntheticView(so, seed);
    KeyFrameOptions fo;
    fo.frame = int(seed);
    const KeyResult r = KeyFrame(model, view.image, fo);
    ASSERT_TRUE(r.usable()) << (r.warnings.empty() ? "" : r.warnings[0]);
    const auto s = ScoreMask(r.mask, view.true_mask);
    EXPECT_GT(s.iou(), 0.985) << "seed " << seed;
    // The floor shadow stays out, the navy trousers stay in (dark navy is within noise of a 35%
    // shadow of the screen in a few pixels, hence 98.5% rather than all).
    const int shadow_px = cv::countNonZero(view.shadow_mask);
    ASSERT_GT(shadow_px, 500);
    EXPECT_LT(cv::countNonZero(r.mask & view.shadow_mask), shadow_px / 100);
    const int navy_px = cv::countNonZero(view.navy_mask);
    EXPECT_GT(cv::countNonZero(r.mask & view.navy_mask), navy_px * 985 / 1000);
    EXPECT_NEAR(r.foreground_fraction, double(cv::countNonZero(r.mask)) / double(r.mask.total()), 1e-12);
  }
}

TEST(KeyFrame, ShadowModelIsWhatKeepsTheShadowOut) {
  SyntheticStudioOptions so;
  KeyerOptions ko;
  ko.shadow.enabled = false;
  const KeyerModel model = ModelFor(so, ko);
  const auto view = RenderSyntheticView(so, 4);
  const KeyResult r = KeyFrame(model, view.image);
  // Without rule (b) the darker floor is foreground: the test above is not passing by accident.
  EXPECT_GT(cv::countNonZero(r.mask & view.shadow_mask), cv::countNonZero(view.shadow_mask) / 2);
}

TEST(KeyFrame, StrongSpillOnNavyIsNotTakenForAShadow) {
  // Dark navy mixed with 45% screen light at the outline is a perfect "shadow" of the screen, but
  // it sits right next to unchanged background, where a soft shadow would be faint.
  SyntheticStudioOptions so;
  so.spill_mix = 0.45;
  KeyerOptions with_edges, without_edges;
  without_edges.shadow.edge_radius = 0;
  const KeyerModel model = ModelFor(so, with_edges), plain = ModelFor(so, without_edges);
  const auto view = RenderSyntheticView(so, 12);
  const KeyResult a = KeyFrame(model, view.image), b = KeyFrame(plain, view.image);
  // Navy over the shadowed floor (the feet) is ambiguous by colour alone; count the rest.
  const cv::Mat navy = view.navy_mask & ~view.shadow_region;
  const int navy_px = cv::countNonZero(navy);
  ASSERT_GT(navy_px, 2000);
  const int found_with = cv::countNonZero(a.mask & navy), found_without = cv::countNonZero(b.mask & navy);
  EXPECT_GT(found_with, navy_px * 99 / 100);
  EXPECT_LT(found_without, found_with - navy_px / 50);  // the rule is what recovers the outline
  // ... and the real (soft) shadow stays out.
  EXPECT_LT(cv::countNonZero(a.mask & view.shadow_mask), cv::countNonZero(view.shadow_mask) / 100);
  EXPECT_GT(ScoreMask(a.mask, view.true_mask).iou(), 0.985);
}

TEST(KeyFrame, NoCleanPlateFallsBackToChromaKeying) {
  SyntheticStudioOptions so;
  so.navy_trousers = false;
  so.shadow = false;
  const KeyerModel model = KeyerModel::Build("cam07", so.width, so.height, CleanPlateStats{}, KeyerOptions());
  EXPECT_EQ(model.mode(), KeyerMode::kChromaOnly);
  ASSERT_FALSE(model.warnings().empty());
  EXPECT_NE(model.warnings()[0].find("cam07"), std::string::npos);
  EXPECT_NE(model.warnings()[0].find("no clean plate"), std::string::npos);
  const auto view = RenderSyntheticView(so, 5);
  const KeyResult r = KeyFrame(model, view.image);
  EXPECT_TRUE(r.flags & kFlagChromaOnly);
  EXPECT_TRUE(r.usable());
  EXPECT_GT(ScoreMask(r.mask, view.true_mask).iou(), 0.95);
}

TEST(KeyFrame, FewCleanPlatesWarn) {
  SyntheticStudioOptions so;
  const KeyerModel model = ModelFor(so, KeyerOptions(), 5);
  EXPECT_EQ(model.mode(), KeyerMode::kCombined);
  ASSERT_FALSE(model.warnings().empty());
  EXPECT_NE(model.warnings().back().find("only 5 clean-plate frames"), std::string::npos);
}

TEST(KeyFrame, CleanPlateOfWrongSizeIsSkipped) {
  SyntheticStudioOptions so;
  std::vector<cv::Mat> plates = RenderSyntheticCleanPlates(so, 3, 1);
  plates.insert(plates.begin() + 1, cv::Mat(10, 10, CV_8UC3, cv::Scalar(0, 0, 0)));
  const CleanPlateStats stats = ComputeCleanPlateStats("cam02", so.width, so.height, plates);
  EXPECT_EQ(stats.frames, 3);
  ASSERT_EQ(stats.warnings.size(), 1u);
  EXPECT_NE(stats.warnings[0].find("cam02, clean-plate frame 1"), std::string::npos) << stats.warnings[0];
}

TEST(KeyFrame, BadFramesAreFlaggedWithCameraAndFrame) {
  SyntheticStudioOptions so;
  const KeyerModel model = ModelFor(so, KeyerOptions());
  KeyFrameOptions fo;
  fo.frame = 42;

  const KeyResult wrong = KeyFrame(model, cv::Mat(100, 100, CV_8UC3, cv::Scalar(200, 80, 20)), fo);
  EXPECT_TRUE(wrong.flags & kFlagWrongSize);
  EXPECT_FALSE(wrong.usable());
  ASSERT_EQ(wrong.warnings.size(), 1u);
  EXPECT_NE(wrong.warnings[0].find("camera camS, frame 42"), std::string::npos) << wrong.warnings[0];
  EXPECT_NE(wrong.warnings[0].find("100x100"), std::string::npos);

  const KeyResult gray = KeyFrame(model, cv::Mat(so.height, so.width, CV_8UC1, cv::Scalar(0)), fo);
  EXPECT_TRUE(gray.flags & kFlagWrongSize);

  const KeyResult missing = KeyFrame(model, cv::Mat(), fo);
  EXPECT_TRUE(missing.flags & kFlagMissing);

  // Lens cap / lights off: black frame.
  const KeyResult black = KeyFrame(model, cv::Mat(so.height, so.width, CV_8UC3, cv::Scalar(3, 3, 3)), fo);
  EXPECT_TRUE(black.flags & kFlagDark);
  EXPECT_TRUE(black.flags & kFlagAllForeground);
  EXPECT_FALSE(black.usable());
  EXPECT_NE(black.warnings[0].find("lens cap"), std::string::npos);

  // Someone right in front of the lens: a skin-coloured blur over most of the view.
  auto view = RenderSyntheticView(so, 9);
  cv::rectangle(view.image, {0, 0}, {so.width * 4 / 5, so.height - 1}, cv::Scalar(120, 150, 205), cv::FILLED);
  const KeyResult covered = KeyFrame(model, view.image, fo);
  EXPECT_TRUE(covered.flags & kFlagAllForeground);
  EXPECT_FALSE(covered.flags & kFlagDark);

  // The empty studio: nothing in view.
  so.figure = false;
  const KeyResult empty = KeyFrame(model, RenderSyntheticView(so, 10).image, fo);
  EXPECT_TRUE(empty.flags & kFlagEmpty);
  EXPECT_EQ(empty.foreground_fraction, 0.0);
}

TEST(KeyFrame, FramesetMatchesSingleFrames) {
  SyntheticStudioOptions so;
  std::vector<KeyerModel> models;
  std::vector<cv::Mat> images;
  for (int i = 0; i < 5; ++i) {
    so.figure_x = 0.3 + 0.1 * i;
    models.push_back(ModelFor(so, KeyerOptions(), 20));
    images.push_back(RenderSyntheticView(so, 20 + i).image);
  }
  const auto all = KeyFrameset(models, images, 3);
  ASSERT_EQ(all.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const KeyResult one = KeyFrame(models[i], images[i]);
    EXPECT_EQ(cv::countNonZero(one.mask != all[i].mask), 0);
    EXPECT_EQ(one.flags, all[i].flags);
  }
}

TEST(KeyFrame, FlagNamesRoundTrip) {
  const std::uint32_t flags = kFlagMissing | kFlagDark | kFlagTouchesBorder;
  std::uint32_t back = 0;
  for (const std::string& n : FlagNames(flags)) back |= ParseFlagName(n);
  EXPECT_EQ(back, flags);
  EXPECT_EQ(ParseFlagName("nonsense"), 0u);
}

TEST(KeyerModel, BadOptionsThrowNamingCameraAndField) {
  KeyerOptions ko;
  ko.stat.threshold = 0;
  try {
    KeyerModel::Build("cam05", 10, 10, CleanPlateStats{}, ko);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam05"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("stat.threshold"), std::string::npos);
  }
}

// A hard shadow: the plate at 35 % of its light inside a sharp-edged rectangle (a one-pixel
// ramp), a dark grey shoe standing in it and touching its edge, and a navy strip with 45 % blue
// spill at its outline on unchanged screen. Returns the image; masks of the shoe, the shadowed
// screen and the navy strip.
cv::Mat HardShadowScene(const SyntheticStudioOptions& so, std::uint64_t seed, cv::Mat* shoe, cv::Mat* shadow,
                        cv::Mat* navy) {
  SyntheticStudioOptions empty = so;
  empty.figure = false;
  cv::Mat image = RenderSyntheticView(empty, seed).image;
  const cv::Rect area(40, 150, 160, 50), boot(150, 150, 30, 24), strip(240, 60, 24, 120);
  *shoe = cv::Mat::zeros(image.size(), CV_8UC1);
  *shadow = cv::Mat::zeros(image.size(), CV_8UC1);
  *navy = cv::Mat::zeros(image.size(), CV_8UC1);
  (*shoe)(boot).setTo(255);
  (*navy)(strip).setTo(255);
  std::mt19937_64 rng(seed + 5);
  std::normal_distribution<float> noise(0.0f, 1.5f);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Point p(x, y);
      cv::Vec3b& px = image.at<cv::Vec3b>(y, x);
      // Distance inside the shadow's rectangle: a ramp of one pixel at its edge.
      const int inside = std::min({x - area.x, area.x + area.width - 1 - x, y - area.y, area.y + area.height - 1 - y});
      const float f = inside < 0 ? 1.0f : inside == 0 ? 0.65f : 0.35f;
      cv::Vec3f c(px[0], px[1], px[2]);
      c *= f;
      if (inside >= 0 && !boot.contains(p)) shadow->at<std::uint8_t>(y, x) = 255;
      if (boot.contains(p)) c = cv::Vec3f(26, 28, 31) + cv::Vec3f(noise(rng), noise(rng), noise(rng));
      if (strip.contains(p)) {
        const int edge = std::min(x - strip.x, strip.x + strip.width - 1 - x);
        const float mix = edge == 0 ? 0.45f : edge == 1 ? 0.2f : 0.0f;
        c = (1.0f - mix) * (cv::Vec3f(48, 22, 18) + cv::Vec3f(noise(rng), noise(rng), noise(rng))) + mix * c;
      }
      for (int k = 0; k < 3; ++k) px[k] = cv::saturate_cast<std::uint8_t>(c[k]);
    }
  return image;
}

TEST(KeyFrame, HardShadowIsBackgroundAndTheShoeInItIsNot) {
  SyntheticStudioOptions so;
  so.shadow = false;
  KeyerOptions hard, soft;
  soft.shadow.spill_radius = 0;         // the soft-shadow rules
  soft.shadow.hard_alpha_min = soft.shadow.alpha_min;
  const KeyerModel model = ModelFor(so, hard), soft_model = ModelFor(so, soft);
  cv::Mat shoe, shadow, navy;
  const cv::Mat image = HardShadowScene(so, 21, &shoe, &shadow, &navy);
  const KeyResult r = KeyFrame(model, image), s = KeyFrame(soft_model, image);
  const int shadow_px = cv::countNonZero(shadow), shoe_px = cv::countNonZero(shoe), navy_px = cv::countNonZero(navy);
  // The 65 %-darker floor is background up to its sharp edge ...
  EXPECT_LT(cv::countNonZero(r.mask & shadow), shadow_px / 200) << "of " << shadow_px;
  // ... the dark shoe standing in it stays foreground, and so does navy spill at an outline.
  EXPECT_GT(cv::countNonZero(r.mask & shoe), shoe_px * 99 / 100);
  EXPECT_GT(cv::countNonZero(r.mask & navy), navy_px * 98 / 100);
  // The soft-shadow rules key the shadow's darkest part and its edge as foreground.
  EXPECT_GT(cv::countNonZero(s.mask & shadow), shadow_px / 20);
}

TEST(KeyFrame, HardShadowRegionLimitsTheHardShadowRules) {
  // A region that excludes the shadow: there, only the soft-shadow rules apply.
  SyntheticStudioOptions so;
  so.shadow = false;
  const CleanPlateStats stats =
      ComputeCleanPlateStats("camS", so.width, so.height, RenderSyntheticCleanPlates(so, 20, 77));
  cv::Mat shoe, shadow, navy;
  const cv::Mat image = HardShadowScene(so, 22, &shoe, &shadow, &navy);
  const cv::Mat everywhere(so.height, so.width, CV_8UC1, cv::Scalar(255)), nowhere = cv::Mat::zeros(so.height, so.width, CV_8UC1);
  const KeyResult in = KeyFrame(KeyerModel::Build("camS", so.width, so.height, stats, KeyerOptions(), everywhere), image);
  const KeyResult out = KeyFrame(KeyerModel::Build("camS", so.width, so.height, stats, KeyerOptions(), nowhere), image);
  const int shadow_px = cv::countNonZero(shadow);
  EXPECT_LT(cv::countNonZero(in.mask & shadow), shadow_px / 200);
  EXPECT_GT(cv::countNonZero(out.mask & shadow), shadow_px / 20);
  // A region of the wrong size is ignored, with a warning.
  const KeyerModel odd = KeyerModel::Build("camS", so.width, so.height, stats, KeyerOptions(), cv::Mat::zeros(4, 4, CV_8UC1));
  EXPECT_EQ(odd.hard_shadow_region(), nullptr);
  ASSERT_FALSE(odd.warnings().empty());
  EXPECT_NE(odd.warnings().back().find("hard-shadow region"), std::string::npos);
}

}  // namespace
}  // namespace hullcap::keying
