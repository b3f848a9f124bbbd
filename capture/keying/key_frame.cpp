#include "capture/keying/key_frame.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hullcap::keying {

namespace {
const char* const kFlagNameTable[] = {"missing", "wrong_size", "empty", "all_foreground", "dark", "", "", "",
                                      "chroma_only", "touches_border"};
constexpr int kFlagNameCount = int(sizeof(kFlagNameTable) / sizeof(kFlagNameTable[0]));

// The constants of rules (b) and (c) in the kernel's fixed-point units (see keyer_model.h).
struct KernelConstants {
  int alpha_min_q, alpha_max_q;  // Q8
  int chroma_scale_q;            // Q8, shadow residual allowed per unit of tol
  int chroma_fraction_q;         // Q8
  int near_scale_q;              // Q8, rule (c) distance per unit of tol
  bool shadow;
};

// Rules (b) and (c) for a pixel that failed rule (a). True = foreground.
inline bool ChangedIsForeground(int b, int g, int r, const KeyerPixel& p, const KernelConstants& k,
                                const ChromaTable& chroma) {
  const int in[3] = {b, g, r};
  if (k.shadow) {
    const int alpha_q = int((std::uint32_t(b + g + r) * p.inv_sum) >> 12);  // Q8 brightness ratio
    if (alpha_q >= k.alpha_min_q && alpha_q <= k.alpha_max_q) {
      bool shadow = true;
      for (int c = 0; c < 3 && shadow; ++c) {
        const int pred16 = (alpha_q * p.mean[c]) >> 4;  // Q4 predicted level
        const int res16 = std::abs(in[c] * 16 - pred16);
        const int allowed16 = ((p.tol[c] * k.chroma_scale_q) >> 4) + ((pred16 * k.chroma_fraction_q) >> 8);
        shadow = res16 <= allowed16;
      }
      if (shadow) return false;
    }
  }
  for (int c = 0; c < 3; ++c)
    if (std::abs(in[c] - p.mean[c]) * 256 > p.tol[c] * k.near_scale_q) return true;
  return !chroma.IsScreen(std::uint8_t(b), std::uint8_t(g), std::uint8_t(r));
}

std::string Where(const KeyerModel& m, int frame) {
  return "camera " + m.camera() + (frame >= 0 ? ", frame " + std::to_string(frame) : std::string()) + ": ";
}

std::string Percent(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f%%", 100.0 * f);
  return buf;
}
}  // namespace

std::vector<std::string> FlagNames(std::uint32_t flags) {
  std::vector<std::string> out;
  for (int i = 0; i < kFlagNameCount; ++i)
    if ((flags >> i) & 1u && kFlagNameTable[i][0]) out.push_back(kFlagNameTable[i]);
  return out;
}

std::uint32_t ParseFlagName(const std::string& name) {
  for (int i = 0; i < kFlagNameCount; ++i)
    if (kFlagNameTable[i][0] && name == kFlagNameTable[i]) return 1u << i;
  return 0;
}

std::uint64_t KeyRows(const KeyerModel& model, const cv::Mat& image, int y0, int y1, cv::Mat* raw) {
  const int width = model.width();
  const ChromaTable& chroma = model.chroma();
  std::uint64_t sum = 0;
  if (model.mode() == KeyerMode::kChromaOnly) {
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* px = image.ptr<std::uint8_t>(y);
      std::uint8_t* out = raw->ptr<std::uint8_t>(y);
      std::uint32_t row_sum = 0;
      for (int x = 0; x < width; ++x) {
        const std::uint8_t b = px[3 * x], g = px[3 * x + 1], r = px[3 * x + 2];
        row_sum += b + g + r;
        out[x] = chroma.IsScreen(b, g, r) ? 0 : 255;
      }
      sum += row_sum;
    }
    return sum;
  }
  const KernelConstants k{model.alpha_min_q(), model.alpha_max_q(), model.chroma_scale_q(),
                          model.chroma_fraction_q(), model.near_scale_q(), model.options().shadow.enabled};
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* px = image.ptr<std::uint8_t>(y);
    const KeyerPixel* pm = model.pixels() + std::size_t(y) * width;
    std::uint8_t* out = raw->ptr<std::uint8_t>(y);
    std::uint32_t row_sum = 0;
    // Pass 1, branch-free and vectorisable: rule (a), the clean-plate box test.
    for (int x = 0; x < width; ++x) {
      const int b = px[3 * x], g = px[3 * x + 1], r = px[3 * x + 2];
      const KeyerPixel& p = pm[x];
      row_sum += std::uint32_t(b + g + r);
      const bool inside = std::abs(b - p.mean[0]) <= p.tol[0] && std::abs(g - p.mean[1]) <= p.tol[1] &&
                          std::abs(r - p.mean[2]) <= p.tol[2];
      out[x] = inside ? 0 : 1;
    }
    sum += row_sum;
    // Pass 2, only for the changed pixels (the performer and shadows): rules (b) and (c).
    int x = 0;
    while (x < width) {
      if (x + 8 <= width) {
        std::uint64_t w;
        std::memcpy(&w, out + x, 8);
        if (w == 0) {
          x += 8;
          continue;
        }
      }
      if (out[x]) {
        out[x] = ChangedIsForeground(px[3 * x], px[3 * x + 1], px[3 * x + 2], pm[x], k, chroma) ? 255 : 0;
      }
      ++x;
    }
  }
  return sum;
}

KeyResult KeyFrame(const KeyerModel& model, const cv::Mat& image, const KeyFrameOptions& options,
                   KeyScratch* scratch) {
  KeyResult res;
  const std::string where = Where(model, options.frame);
  if (model.mode() == KeyerMode::kChromaOnly) res.flags |= kFlagChromaOnly;
  if (image.empty()) {
    res.flags |= kFlagMissing;
    res.warnings.push_back(where + "no image (missing or unreadable); silhouette flagged");
    return res;
  }
  if (image.type() != CV_8UC3 || image.cols != model.width() || image.rows != model.height()) {
    res.flags |= kFlagWrongSize;
    res.warnings.push_back(where + "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                           (image.type() != CV_8UC3 ? " and not 8-bit colour" : "") + ", the camera is " +
                           std::to_string(model.width()) + "x" + std::to_string(model.height()) +
                           " 8-bit colour; silhouette flagged");
    return res;
  }
  static thread_local KeyScratch tls;
  KeyScratch& s = scratch ? *scratch : tls;
  const int width = model.width(), height = model.height();
  s.raw.create(height, width, CV_8UC1);

  std::uint64_t sum;
  if (options.parallel_rows) {
    sum = tbb::parallel_reduce(
        tbb::blocked_range<int>(0, height, 32), std::uint64_t(0),
        [&](const tbb::blocked_range<int>& r, std::uint64_t acc) {
          return acc + KeyRows(model, image, r.begin(), r.end(), &s.raw);
        },
        [](std::uint64_t a, std::uint64_t b) { return a + b; });
  } else {
    sum = KeyRows(model, image, 0, height, &s.raw);
  }

  res.mask.create(height, width, CV_8UC1);
  res.cleanup = CleanupMask(s.raw, model.options().cleanup, &res.mask, &s.cleanup);
  const double area = double(width) * height;
  res.raw_foreground_fraction = double(res.cleanup.raw_foreground_pixels) / area;
  res.foreground_fraction = double(res.cleanup.foreground_pixels) / area;
  if (model.options().cleanup.trimap_radius > 0) res.trimap = MakeTrimap(res.mask, model.options().cleanup.trimap_radius);

  const FrameCheckOptions& chk = model.options().checks;
  const double brightness = double(sum) / (3.0 * area);
  if (model.mode() == KeyerMode::kCombined && model.plate_brightness() > 0) {
    res.brightness_ratio = brightness / model.plate_brightness();
    if (res.brightness_ratio < chk.min_brightness_ratio) {
      res.flags |= kFlagDark;
      res.warnings.push_back(where + "the image has " + Percent(res.brightness_ratio) +
                             " of the clean plate's brightness (lens cap on or studio lights off?); silhouette flagged");
    }
  } else if (brightness < 255.0 * model.options().chroma.value_min) {
    res.flags |= kFlagDark;
    res.warnings.push_back(where + "the image is almost black (lens cap on or studio lights off?); silhouette flagged");
  }
  if (res.foreground_fraction > chk.max_foreground_fraction) {
    res.flags |= kFlagAllForeground;
    res.warnings.push_back(where + Percent(res.foreground_fraction) +
                           " of the view is foreground (lens covered, lights off or someone in front of the "
                           "camera?); silhouette flagged");
  } else if (res.foreground_fraction < chk.min_foreground_fraction) {
    res.flags |= kFlagEmpty;
    res.warnings.push_back(where + "the silhouette is empty (nobody in view?); silhouette flagged");
  }
  if (res.cleanup.touches_border) res.flags |= kFlagTouchesBorder;
  return res;
}

std::vector<KeyResult> KeyFrameset(const std::vector<KeyerModel>& models, const std::vector<cv::Mat>& images,
                                   int frame) {
  CV_Assert(models.size() == images.size());
  std::vector<KeyResult> out(models.size());
  tbb::enumerable_thread_specific<KeyScratch> scratch;
  tbb::parallel_for(std::size_t(0), models.size(), [&](std::size_t i) {
    KeyFrameOptions o;
    o.frame = frame;
    o.parallel_rows = false;
    out[i] = KeyFrame(models[i], images[i], o, &scratch.local());
  });
  return out;
}

bool ReferenceIsForeground(const cv::Vec3b& bgr, const cv::Vec3f& mean, const cv::Vec3f& stddev, bool have_plate,
                           const KeyerOptions& o) {
  if (!have_plate) return !IsScreenColour(bgr[0], bgr[1], bgr[2], o.chroma);
  double sigma[3], delta = 0, sum_i = 0, sum_m = 0;
  for (int c = 0; c < 3; ++c) {
    sigma[c] = std::max(double(stddev[c]), o.stat.sigma_floor);
    delta = std::max(delta, std::fabs(bgr[c] - mean[c]) / sigma[c]);
    sum_i += bgr[c];
    sum_m += mean[c];
  }
  if (delta <= o.stat.threshold) return false;
  if (o.shadow.enabled && sum_m > 0) {
    const double alpha = sum_i / sum_m;
    if (alpha >= o.shadow.alpha_min && alpha <= o.shadow.alpha_max) {
      bool shadow = true;
      for (int c = 0; c < 3; ++c) {
        const double pred = alpha * mean[c];
        shadow = shadow && std::fabs(bgr[c] - pred) <= o.shadow.chroma_threshold * sigma[c] + o.shadow.chroma_fraction * pred;
      }
      if (shadow) return false;
    }
  }
  if (delta <= o.stat.near_threshold && IsScreenColour(bgr[0], bgr[1], bgr[2], o.chroma)) return false;
  return true;
}

}  // namespace hullcap::keying
