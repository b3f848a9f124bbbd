// A small synthetic blue-screen studio for keying tests and benchmarks (no simulator needed): an
// unevenly lit blue screen, sensor noise, a soft floor shadow, and a figure with a light shirt, skin,
// and dark navy trousers whose outline carries blue spill. Deterministic for a given seed.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace hullcap::keying::testing {

struct SyntheticStudioOptions {
  int width = 320, height = 240;
  cv::Vec3f screen_bgr{185.0f, 75.0f, 20.0f};  // studio blue
  double noise_sigma = 2.0;                   // levels
  bool shadow = true;                         // soft shadow under the figure, darkest alpha below
  double shadow_alpha = 0.45;
  bool spill = true;                          // outline pixels mixed towards the screen colour
  double spill_mix = 0.25;
  bool navy_trousers = true;
  bool figure = true;
  double figure_x = 0.5;                      // horizontal centre, fraction of the width
};

struct SyntheticView {
  cv::Mat image;       // CV_8UC3
  cv::Mat true_mask;   // CV_8UC1 255 = figure
  cv::Mat shadow_mask; // CV_8UC1 255 = floor in shadow (alpha < 0.9) outside the figure
  cv::Mat navy_mask;   // CV_8UC1 255 = trouser pixels
  cv::Mat shadow_region;  // CV_8UC1 255 = the screen behind the pixel is shadowed at all (figure or not)
};

inline double Lighting(int x, int y, int w, int h) {
  const double u = (x - 0.5 * w) / w, v = (y - 0.5 * h) / h;
  return (0.85 + 0.25 * (double(x) / w) - 0.1 * (double(y) / h)) * (1.0 - 0.5 * (u * u + v * v));
}

inline SyntheticView RenderSyntheticView(const SyntheticStudioOptions& o, std::uint64_t seed) {
  const int w = o.width, h = o.height;
  SyntheticView v;
  v.true_mask = cv::Mat::zeros(h, w, CV_8UC1);
  v.navy_mask = cv::Mat::zeros(h, w, CV_8UC1);
  cv::Mat shirt = cv::Mat::zeros(h, w, CV_8UC1), skin = cv::Mat::zeros(h, w, CV_8UC1);
  const double s = h / 240.0;
  const int cx = int(o.figure_x * w);
  auto P = [&](double x, double y) { return cv::Point(int(cx + x * s), int(y * s)); };
  if (o.figure) {
    cv::circle(skin, P(0, 40), int(14 * s), 255, cv::FILLED);                       // head
    cv::rectangle(shirt, P(-22, 56), P(22, 130), 255, cv::FILLED);                 // torso
    cv::line(shirt, P(-22, 62), P(-48, 120), 255, int(9 * s));                     // arms
    cv::line(shirt, P(22, 62), P(52, 100), 255, int(9 * s));
    cv::circle(skin, P(-50, 124), int(6 * s), 255, cv::FILLED);                    // hands
    cv::circle(skin, P(55, 97), int(6 * s), 255, cv::FILLED);
    cv::Mat legs = cv::Mat::zeros(h, w, CV_8UC1);
    cv::line(legs, P(-11, 128), P(-18, 212), 255, int(15 * s));
    cv::line(legs, P(11, 128), P(20, 212), 255, int(15 * s));
    cv::ellipse(legs, P(-22, 216), cv::Size(int(12 * s), int(5 * s)), 0, 0, 360, 255, cv::FILLED);  // feet
    cv::ellipse(legs, P(24, 216), cv::Size(int(12 * s), int(5 * s)), 0, 0, 360, 255, cv::FILLED);
    v.true_mask = shirt | skin | legs;
    legs.copyTo(v.navy_mask);
    if (!o.navy_trousers) v.navy_mask.setTo(0);
  }
  // Distance to the outline (inside the figure) for spill.
  cv::Mat dist;
  cv::distanceTransform(v.true_mask, dist, cv::DIST_L2, 3);

  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, float(o.noise_sigma));
  v.image.create(h, w, CV_8UC3);
  v.shadow_mask = cv::Mat::zeros(h, w, CV_8UC1);
  v.shadow_region = cv::Mat::zeros(h, w, CV_8UC1);
  const cv::Vec3f shirt_bgr(205, 200, 196), skin_bgr(120, 150, 205), navy_bgr(48, 22, 18), trousers_bgr(120, 120, 120);
  const double shadow_cy = 218 * s, shadow_rx = 70 * s, shadow_ry = 16 * s;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double light = Lighting(x, y, w, h);
      cv::Vec3f bg = o.screen_bgr * float(light);
      if (o.shadow && o.figure) {
        const double dx = (x - cx) / shadow_rx, dy = (y - shadow_cy) / shadow_ry;
        const double r2 = dx * dx + dy * dy;
        if (r2 < 1.0) {
          const double alpha = o.shadow_alpha + (1.0 - o.shadow_alpha) * r2;  // soft edge
          bg *= float(alpha);
          v.shadow_region.at<std::uint8_t>(y, x) = 255;
          if (alpha < 0.9 && !v.true_mask.at<std::uint8_t>(y, x)) v.shadow_mask.at<std::uint8_t>(y, x) = 255;
        }
      }
      cv::Vec3f c = bg;
      if (v.true_mask.at<std::uint8_t>(y, x)) {
        if (skin.at<std::uint8_t>(y, x))
          c = skin_bgr;
        else if (shirt.at<std::uint8_t>(y, x))
          c = shirt_bgr;
        else
          c = o.navy_trousers ? navy_bgr : trousers_bgr;
        c *= float(0.8 + 0.2 * light);
        if (o.spill) {  // strongest at the outline, fading inwards (as in the simulator)
          const float mix = float(o.spill_mix) * std::exp(-(dist.at<float>(y, x) - 1.0f) / 1.5f);
          c = (1.0f - mix) * c + mix * bg;
        }
      }
      cv::Vec3b& out = v.image.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) out[k] = cv::saturate_cast<std::uint8_t>(c[k] + noise(rng));
    }
  return v;
}

inline std::vector<cv::Mat> RenderSyntheticCleanPlates(SyntheticStudioOptions o, int count, std::uint64_t seed) {
  o.figure = false;
  std::vector<cv::Mat> out;
  for (int k = 0; k < count; ++k) out.push_back(RenderSyntheticView(o, seed + 1000 + k).image);
  return out;
}

struct MaskScore {
  long tp = 0, fp = 0, fn = 0;
  double iou() const { return tp + fp + fn ? double(tp) / double(tp + fp + fn) : 1.0; }
};
inline MaskScore ScoreMask(const cv::Mat& mask, const cv::Mat& truth) {
  MaskScore s;
  s.tp = cv::countNonZero(mask & truth);
  s.fp = cv::countNonZero(mask & ~truth);
  s.fn = cv::countNonZero(~mask & truth);
  return s;
}

}  // namespace hullcap::keying::testing
