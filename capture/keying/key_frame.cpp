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

// The constants of rules (b) and (c) in the kernel's fixed-point units (see keyer_model.h).
struct KernelConstants {
  int alpha_min_q, hard_alpha_min_q, alpha_max_q;  // Q8
  int chroma_scale_q;            // Q8, shadow residual allowed per unit of tol
  int chroma_fraction_q;         // Q8
  int near_scale_q;              // Q8, rule (c) distance per unit of tol
  int edge_drop_q;               // Q8, shadows this far below rule (a)'s limit are checked against
                                 // their neighbours; < 0: never
  bool shadow;
};

// Rules (b) and (c) for a pixel that failed rule (a): a RawClass code.
inline std::uint8_t ClassifyChanged(const std::uint8_t* in, const std::uint8_t* mean, const std::uint8_t* tol,
                                    std::uint32_t inv_sum, int alpha_min_q, const KernelConstants& k,
                                    const ChromaTable& chroma) {
  if (k.shadow) {
    const int alpha_q = int((std::uint32_t(in[0] + in[1] + in[2]) * inv_sum) >> 12);  // Q8 brightness ratio
    if (alpha_q >= alpha_min_q && alpha_q <= k.alpha_max_q) {
      bool shadow = true;
      for (int c = 0; c < 3 && shadow; ++c) {
        const int pred16 = (alpha_q * mean[c]) >> 4;  // Q4 predicted level
        const int res16 = std::abs(in[c] * 16 - pred16);
        const int allowed16 = ((tol[c] * k.chroma_scale_q) >> 4) + ((pred16 * k.chroma_fraction_q) >> 8);
        shadow = res16 <= allowed16;
      }
      if (!shadow) {
      } else if (k.edge_drop_q < 0) {
        return kRawKeyed;
      } else {
        // Rule (a)'s limit as a brightness ratio: 1 - sum(tol) / sum(mean).
        const int box_q = 256 - int((std::uint32_t(tol[0] + tol[1] + tol[2]) * inv_sum) >> 12);
        return alpha_q < box_q - k.edge_drop_q ? kRawDeepShadow : kRawKeyed;
      }
    }
  }
  for (int c = 0; c < 3; ++c)
    if (std::abs(in[c] - mean[c]) * 256 > tol[c] * k.near_scale_q) return kRawForeground;
  return chroma.IsScreen(in[0], in[1], in[2]) ? kRawKeyed : kRawForeground;
}

// Under ThreadSanitizer the clones' resolver, which runs while the program is being loaded, is
// instrumented and crashes before the sanitizer has started: one plain version there.
#if defined(__SANITIZE_THREAD__)
#define HULLCAP_AVX2_CLONES
#else
#define HULLCAP_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#endif

// Rule (a) for one row: out[x] = 1 where the pixel left the clean plate's box, else 0. Returns the
// sum of all channels. Plain loops that GCC vectorises; cloned for AVX2 with a run-time choice.
HULLCAP_AVX2_CLONES std::uint32_t BoxRow(
    const std::uint8_t* __restrict px, const std::uint8_t* __restrict mean, const std::uint8_t* __restrict tol,
    std::uint8_t* __restrict out, int n) {
  std::uint32_t sum = 0;
  for (int x = 0; x < n; ++x) {
    const std::uint8_t b = px[3 * x], g = px[3 * x + 1], r = px[3 * x + 2];
    const std::uint8_t mb = mean[3 * x], mg = mean[3 * x + 1], mr = mean[3 * x + 2];
    const std::uint8_t db = std::uint8_t(std::max(b, mb) - std::min(b, mb));
    const std::uint8_t dg = std::uint8_t(std::max(g, mg) - std::min(g, mg));
    const std::uint8_t dr = std::uint8_t(std::max(r, mr) - std::min(r, mr));
    out[x] = std::uint8_t((db > tol[3 * x]) | (dg > tol[3 * x + 1]) | (dr > tol[3 * x + 2]));
    sum += std::uint32_t(b + g + r);
  }
  return sum;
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
  const KernelConstants k{model.alpha_min_q(),       model.hard_alpha_min_q(), model.alpha_max_q(),
                          model.chroma_scale_q(),    model.chroma_fraction_q(), model.near_scale_q(),
                          model.edge_drop_q(),       model.options().shadow.enabled};
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = std::size_t(y) * width;
    const std::uint8_t* px = image.ptr<std::uint8_t>(y);
    const std::uint8_t* mean = model.mean_bgr() + 3 * row;
    const std::uint8_t* tol = model.tol_bgr() + 3 * row;
    const std::uint16_t* inv_sum = model.inv_sum() + row;
    const std::uint8_t* region = model.hard_shadow_region() ? model.hard_shadow_region() + row : nullptr;
    std::uint8_t* out = raw->ptr<std::uint8_t>(y);
    // Pass 1, branch-free and vectorised: rule (a), the clean-plate box test.
    sum += BoxRow(px, mean, tol, out, width);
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
      if (out[x])
        out[x] = ClassifyChanged(px + 3 * x, mean + 3 * x, tol + 3 * x, inv_sum[x],
                                 !region || region[x] ? k.hard_alpha_min_q : k.alpha_min_q, k, chroma);
      ++x;
    }
  }
  return sum;
}

namespace {
// The spill test of step 2 for the deep shadow at (x, y), next to unchanged background: true when
// the pixel is better explained as blue spill over a garment colour F within `radius`
// (I = S + m (F - S), 0 <= m <= 1, S the plate; F the interior foreground pixel that explains it
// best) than as a shadow (I = alpha S), comparing the residuals' lengths with one sigma of noise
// in the spill's favour. Without an interior foreground pixel near it, it is a shadow's edge.
bool ExplainedBySpill(const KeyerModel& model, const cv::Mat& image, const cv::Mat& raw, int x, int y, int radius) {
  const int width = raw.cols, height = raw.rows;
  const std::size_t at = std::size_t(y) * width + x;
  const std::uint8_t* in = image.ptr<std::uint8_t>(y) + 3 * x;
  const std::uint8_t* mean = model.mean_bgr() + 3 * at;
  const std::uint8_t* tol = model.tol_bgr() + 3 * at;
  double sum_i = 0, sum_m = 0, noise2 = 0, d_in[3];
  for (int c = 0; c < 3; ++c) {
    sum_i += in[c], sum_m += mean[c];
    d_in[c] = double(in[c]) - mean[c];
    const double sigma = tol[c] / model.options().stat.threshold;
    noise2 += sigma * sigma;
  }
  const double alpha = sum_i / std::max(1.0, sum_m);
  double shadow2 = 0;
  for (int c = 0; c < 3; ++c) shadow2 += (in[c] - alpha * mean[c]) * (in[c] - alpha * mean[c]);
  double spill2 = -1;
  for (int v = std::max(0, y - radius); v <= std::min(height - 1, y + radius); ++v) {
    const std::uint8_t* r = raw.ptr<std::uint8_t>(v);
    const std::uint8_t* px = image.ptr<std::uint8_t>(v);
    for (int u = std::max(0, x - radius); u <= std::min(width - 1, x + radius); ++u) {
      // F is a garment's own colour: a foreground pixel inside foreground, not an outline pixel
      // that is itself a mixture with the background.
      if (r[u] != kRawForeground || u == 0 || u == width - 1 || v == 0 || v == height - 1) continue;
      if (r[u - 1] != kRawForeground || r[u + 1] != kRawForeground || raw.ptr<std::uint8_t>(v - 1)[u] != kRawForeground ||
          raw.ptr<std::uint8_t>(v + 1)[u] != kRawForeground)
        continue;
      const std::uint8_t* f = px + 3 * u;
      double d[3], dd = 0, di = 0;
      for (int c = 0; c < 3; ++c) d[c] = double(f[c]) - mean[c], dd += d[c] * d[c], di += d[c] * d_in[c];
      const double m = dd > 0 ? std::clamp(di / dd, 0.0, 1.0) : 0.0;
      double e2 = 0;
      for (int c = 0; c < 3; ++c) e2 += (d_in[c] - m * d[c]) * (d_in[c] - m * d[c]);
      if (spill2 < 0 || e2 < spill2) spill2 = e2;
    }
  }
  if (spill2 < 0) return false;
  return std::sqrt(spill2) <= std::sqrt(shadow2) + std::sqrt(noise2);
}
}  // namespace

void ResolveShadowEdges(const KeyerModel& model, const cv::Mat& image, cv::Mat* raw, int y0, int y1) {
  const int radius = model.options().shadow.edge_radius;
  const int spill_radius = model.options().shadow.spill_radius;
  const std::uint8_t* region = model.hard_shadow_region();
  const int width = raw->cols, height = raw->rows;
  for (int y = y0; y < y1; ++y) {
    std::uint8_t* row = raw->ptr<std::uint8_t>(y);
    if (!std::memchr(row, kRawDeepShadow, width)) continue;
    const int ya = std::max(0, y - radius), yb = std::min(height - 1, y + radius);
    for (int x = 0; x < width; ++x) {
      if (row[x] != kRawDeepShadow) continue;
      const int xa = std::max(0, x - radius), xb = std::min(width - 1, x + radius);
      bool near_unchanged = false;
      for (int v = ya; v <= yb && !near_unchanged; ++v) {
        const std::uint8_t* r = raw->ptr<std::uint8_t>(v);
        for (int u = xa; u <= xb; ++u)
          if (r[u] == kRawUnchanged) {
            near_unchanged = true;
            break;
          }
      }
      // Where no hard shadow can lie (or with the spill test off), every such pixel is foreground.
      const bool may_be_hard = spill_radius > 0 && (!region || region[std::size_t(y) * width + x]);
      const bool foreground = near_unchanged && (!may_be_hard || ExplainedBySpill(model, image, *raw, x, y, spill_radius));
      // Decided pixels take codes other than kRawUnchanged and kRawForeground, so later decisions
      // read the same input.
      row[x] = foreground ? kRawEdgeForeground : kRawKeyed;
    }
  }
}

void FinishRaw(cv::Mat* raw, int y0, int y1) {
  const int width = raw->cols;
  for (int y = y0; y < y1; ++y) {
    std::uint8_t* row = raw->ptr<std::uint8_t>(y);
    for (int x = 0; x < width; ++x) row[x] = row[x] == kRawForeground || row[x] == kRawEdgeForeground ? 255 : 0;
  }
}

int RefineOutline(const KeyerModel& model, const cv::Mat& image, cv::Mat* raw) {
  const double min_mix = model.options().cleanup.outline_min_mix;
  if (model.mode() != KeyerMode::kCombined || min_mix <= 0) return 0;
  const int width = raw->cols, height = raw->rows;
  const auto fg = [&](int x, int y) { return raw->ptr<std::uint8_t>(y)[x] != 0; };
  std::vector<int> drop;
  for (int y = 2; y < height - 2; ++y) {
    const std::uint8_t* row = raw->ptr<std::uint8_t>(y);
    const std::uint8_t* up = raw->ptr<std::uint8_t>(y - 1);
    const std::uint8_t* down = raw->ptr<std::uint8_t>(y + 1);
    for (int x = 2; x < width - 2; ++x) {
      if (x + 8 <= width - 2) {  // skip empty stretches 8 pixels at a time
        std::uint64_t w;
        std::memcpy(&w, row + x, 8);
        if (w == 0) {
          x += 7;
          continue;
        }
      }
      if (!row[x] || (row[x - 1] && row[x + 1] && up[x] && down[x])) continue;
      // An outline pixel. F: the body colour 2 or 3 pixels inwards (away from the background
      // neighbours), whichever differs more from the plate.
      const int gx = int(row[x + 1] != 0) - int(row[x - 1] != 0), gy = int(down[x] != 0) - int(up[x] != 0);
      if (gx == 0 && gy == 0) continue;  // a thin part: background on both sides, keep it
      const std::uint8_t* mean = model.mean_bgr() + 3 * (std::size_t(y) * width + x);
      const std::uint8_t* in = image.ptr<std::uint8_t>(y) + 3 * x;
      int best = -1, fb = 0, fgc = 0, fr = 0;
      for (int step = 2; step <= 3; ++step) {
        const int u = std::clamp(x + step * gx, 0, width - 1), v = std::clamp(y + step * gy, 0, height - 1);
        if (!fg(u, v)) continue;
        const std::uint8_t* px = image.ptr<std::uint8_t>(v) + 3 * u;
        const int db = px[0] - mean[0], dg = px[1] - mean[1], dr = px[2] - mean[2];
        const int d2 = db * db + dg * dg + dr * dr;
        if (d2 > best) best = d2, fb = db, fgc = dg, fr = dr;
      }
      if (best < 400) continue;  // no interior pixel clearly apart from the screen (thin parts): keep
      const int ib = in[0] - mean[0], ig = in[1] - mean[1], ir = in[2] - mean[2];
      const double mix = double(ib * fb + ig * fgc + ir * fr) / double(best);
      if (mix < min_mix) drop.push_back(y * width + x);
    }
  }
  for (int i : drop) raw->data[std::size_t(i / width) * raw->step + i % width] = 0;
  return int(drop.size());
}

std::uint64_t KeyRaw(const KeyerModel& model, const cv::Mat& image, cv::Mat* raw, bool parallel) {
  const int height = model.height();
  raw->create(height, model.width(), CV_8UC1);
  const bool edges = model.mode() == KeyerMode::kCombined && model.options().shadow.enabled &&
                     model.options().shadow.edge_radius > 0;
  if (!parallel) {
    const std::uint64_t sum = KeyRows(model, image, 0, height, raw);
    if (edges) ResolveShadowEdges(model, image, raw, 0, height);
    if (model.mode() == KeyerMode::kCombined) FinishRaw(raw, 0, height);
    return sum;
  }
  const tbb::blocked_range<int> rows(0, height, 32);
  const std::uint64_t sum = tbb::parallel_reduce(
      rows, std::uint64_t(0),
      [&](const tbb::blocked_range<int>& r, std::uint64_t acc) { return acc + KeyRows(model, image, r.begin(), r.end(), raw); },
      [](std::uint64_t a, std::uint64_t b) { return a + b; });
  if (edges)
    tbb::parallel_for(rows, [&](const tbb::blocked_range<int>& r) {
      ResolveShadowEdges(model, image, raw, r.begin(), r.end());
    });
  if (model.mode() == KeyerMode::kCombined)
    tbb::parallel_for(rows, [&](const tbb::blocked_range<int>& r) { FinishRaw(raw, r.begin(), r.end()); });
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
  const std::uint64_t sum = KeyRaw(model, image, &s.raw, options.parallel_rows);
  res.outline_dropped = RefineOutline(model, image, &s.raw);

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

bool ReferenceIsForeground(const cv::Vec3b& bgr, const cv::Vec3f& mean, const cv::Vec3f& sigma_in, bool have_plate,
                           const KeyerOptions& o) {
  if (!have_plate) return !IsScreenColour(bgr[0], bgr[1], bgr[2], o.chroma);
  double sigma[3], delta = 0, sum_i = 0, sum_m = 0;
  for (int c = 0; c < 3; ++c) {
    sigma[c] = std::max(double(sigma_in[c]), o.stat.sigma_floor);
    delta = std::max(delta, std::fabs(bgr[c] - mean[c]) / sigma[c]);
    sum_i += bgr[c];
    sum_m += mean[c];
  }
  if (delta <= o.stat.threshold) return false;
  if (o.shadow.enabled && sum_m > 0) {
    const double alpha = sum_i / sum_m;
    if (alpha >= o.shadow.hard_alpha_min && alpha <= o.shadow.alpha_max) {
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
