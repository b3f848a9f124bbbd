#include "capture/keying/auto_tune.h"

#include "capture/keying/chroma_key.h"
#include "capture/keying/clean_plate_stats.h"
#include "capture/keying/key_frame.h"
#include "common/input_error.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>

namespace hullcap::keying {

namespace {
std::string Fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}
}  // namespace

std::string AutoTuneOptions::Check() const {
  if (!(target_false_positive_rate > 0 && target_false_positive_rate < 0.01))
    return "auto-tune option target_false_positive_rate must be in (0, 0.01)";
  if (!(threshold_margin >= 1 && threshold_margin <= 3)) return "auto-tune option threshold_margin must be in [1, 3]";
  if (!(min_threshold >= 1 && min_threshold <= max_threshold && max_threshold <= 50))
    return "auto-tune options min_threshold and max_threshold must satisfy 1 <= min <= max <= 50";
  if (!(hue_margin_deg >= 0 && hue_margin_deg <= 60)) return "auto-tune option hue_margin_deg must be in [0, 60]";
  if (!(max_speckle_fraction > 0 && max_speckle_fraction < 0.1))
    return "auto-tune option max_speckle_fraction must be in (0, 0.1)";
  return "";
}

std::string AutoTuneResult::Summary() const {
  std::string s = Fmt("threshold %.2f sigma (plate noise %.2f levels, false positives %.1e)",
                      options.stat.threshold, plate_sigma_median, plate_false_positive_rate);
  s += Fmt(", hue %.0f +- %.0f deg, saturation >= %.2f", options.chroma.hue_centre_deg,
           options.chroma.hue_half_width_deg, options.chroma.saturation_min);
  if (frame_speckle_fraction > 0) s += Fmt(", frame specks %.1e", frame_speckle_fraction);
  return s;
}

AutoTuneResult AutoTune(const std::string& camera, int width, int height, const std::vector<cv::Mat>& plates_in,
                        const std::vector<cv::Mat>& frames, const KeyerOptions& base, const AutoTuneOptions& o,
                        const CleanPlateStats* plate_stats) {
  const std::string err = o.Check();
  if (!err.empty()) throw InputError("camera " + camera + ": " + err);
  const std::string base_err = base.Check();
  if (!base_err.empty()) throw InputError("camera " + camera + ": " + base_err);
  AutoTuneResult res;
  res.options = base;
  const std::string who = "camera " + camera + ": ";
  std::vector<cv::Mat> plates;
  for (const cv::Mat& p : plates_in)
    if (!p.empty() && p.type() == CV_8UC3 && p.cols == width && p.rows == height) plates.push_back(p);
  // The statistics of all plates (the accumulator skips what the filter above skips): computed once.
  std::optional<CleanPlateStats> computed;
  const auto all_plates = [&]() -> const CleanPlateStats& {
    if (plate_stats) return *plate_stats;
    if (!computed) computed = ComputeCleanPlateStats(camera, width, height, plates);
    return *computed;
  };

  // 1. Threshold from split halves of the clean plate.
  if (plates.size() >= 4) {
    std::vector<cv::Mat> a, b;
    for (std::size_t i = 0; i < plates.size(); ++i) (i % 2 ? b : a).push_back(plates[i]);
    const CleanPlateStats half = ComputeCleanPlateStats(camera, width, height, a);
    const cv::Mat half_sigma = EffectiveSigma(half, base.stat);
    // Histogram of the largest normalised distance, 0.05-sigma bins up to 60 sigma.
    constexpr int kBins = 1200;
    constexpr double kBin = 0.05;
    std::vector<long long> hist(kBins + 1, 0);
    std::vector<double> sigma_max;
    std::mutex mu;
    tbb::parallel_for(0, height, [&](int y) {
      std::vector<long long> h(kBins + 1, 0);
      std::vector<double> sm;
      const float* m = half.mean.ptr<float>(y);
      const float* s = half_sigma.ptr<float>(y);
      for (int x = 0; x < width; ++x) {
        double inv[3], big = 0;
        for (int c = 0; c < 3; ++c) {
          const double sg = s[3 * x + c];
          inv[c] = 1.0 / sg;
          big = std::max(big, sg);
        }
        if (x % 4 == 0 && y % 4 == 0) sm.push_back(big);
        for (const cv::Mat& img : b) {
          const std::uint8_t* p = img.ptr<std::uint8_t>(y) + 3 * x;
          double d = 0;
          for (int c = 0; c < 3; ++c) d = std::max(d, std::fabs(p[c] - m[3 * x + c]) * inv[c]);
          ++h[std::min(kBins, int(d / kBin))];
        }
      }
      std::lock_guard<std::mutex> lock(mu);
      for (int i = 0; i <= kBins; ++i) hist[i] += h[i];
      sigma_max.insert(sigma_max.end(), sm.begin(), sm.end());
    });
    long long total = 0;
    for (long long v : hist) total += v;
    const long long allowed = (long long)(o.target_false_positive_rate * double(total));
    long long above = 0;
    int bin = kBins;
    while (bin > 0 && above + hist[bin] <= allowed) above += hist[bin--];
    res.measured_threshold = (bin + 1) * kBin;
    res.plate_sigma_median = Quantile(sigma_max, 0.5);
    const double t = std::clamp(res.measured_threshold * o.threshold_margin, o.min_threshold, o.max_threshold);
    res.options.stat.threshold = t;
    res.options.stat.near_threshold = std::max(res.options.stat.near_threshold, t);
    long long over = 0;
    for (int i = std::min(kBins, int(t / kBin)); i <= kBins; ++i) over += hist[i];
    res.plate_false_positive_rate = double(over) / double(std::max<long long>(1, total));
    res.tuned_threshold = true;
    res.notes.push_back(who + Fmt("clean-plate noise %.2f levels (median); threshold %.2f sigma (measured %.2f)",
                                  res.plate_sigma_median, t, res.measured_threshold));
  } else {
    res.notes.push_back(who + "fewer than 4 clean-plate frames; the threshold keeps its configured value");
  }

  // 2. Screen-colour window from the clean plate's colours.
  if (o.tune_chroma && !plates.empty()) {
    const CleanPlateStats& all = all_plates();
    std::vector<double> hue, sat, val;
    double sx = 0, sy = 0;
    for (int y = 0; y < height; y += 2) {
      const float* m = all.mean.ptr<float>(y);
      for (int x = 0; x < width; x += 2) {
        const Hsv h = BgrToHsv(m[3 * x], m[3 * x + 1], m[3 * x + 2]);
        // Only what plausibly is the screen (ceiling, rigging and the like are not).
        if (h.s < 0.3 || HueDistanceDeg(h.h_deg, base.chroma.hue_centre_deg) > 60) continue;
        hue.push_back(h.h_deg);
        sat.push_back(h.s);
        val.push_back(h.v);
        sx += std::cos(h.h_deg * M_PI / 180), sy += std::sin(h.h_deg * M_PI / 180);
      }
    }
    const double share = double(hue.size()) / (double(width / 2 + width % 2) * double(height / 2 + height % 2));
    if (share < 0.2) {
      res.notes.push_back(who + Fmt("only %.0f%% of the clean plate looks like the blue screen; the colour window "
                                    "keeps its configured values",
                                    100 * share));
    } else {
      double centre = std::atan2(sy, sx) * 180 / M_PI;
      if (centre < 0) centre += 360;
      std::vector<double> spread(hue.size());
      for (std::size_t i = 0; i < hue.size(); ++i) spread[i] = HueDistanceDeg(hue[i], centre);
      ChromaKeyOptions& c = res.options.chroma;
      c.hue_centre_deg = std::fmod(centre, 360.0);
      c.hue_half_width_deg = std::clamp(Quantile(spread, 0.995) + o.hue_margin_deg, 15.0, 60.0);
      c.saturation_min = std::clamp(0.6 * Quantile(sat, 0.005), 0.2, 0.7);
      // The darkest shadow still counts as screen in chroma-only keying.
      c.value_min = std::clamp(base.shadow.alpha_min * Quantile(val, 0.005), 0.04, 0.4);
      res.tuned_chroma = true;
      res.notes.push_back(who + Fmt("screen hue %.0f deg +- %.0f, saturation >= %.2f", c.hue_centre_deg,
                                    c.hue_half_width_deg, c.saturation_min));
    }
  }

  // 3. Frames: their noise against the plate's (a gain raised after the plate was shot), then
  //    raise the threshold while the background still speckles.
  if (!frames.empty() && plates.size() >= 1) {
    const CleanPlateStats& stats = all_plates();
    {
      KeyerOptions unit = res.options;
      unit.stat.noise_gain = 1.0;
      const cv::Mat sigma = EffectiveSigma(stats, unit.stat);
      // Robust spread of z = (I - mean) / sigma over the background: the median of |z| is 0.674 for
      // unit Gaussian noise. Pixels with |z| >= 20 (the performer, deep shadow) are left out.
      std::vector<double> gains;
      for (const cv::Mat& f : frames) {
        if (f.empty() || f.type() != CV_8UC3 || f.cols != width || f.rows != height) continue;
        std::vector<double> z;
        z.reserve(std::size_t(width) * height * 3 / 4);
        long pixels = 0, background = 0;
        for (int y = 0; y < height; y += 2) {
          const std::uint8_t* p = f.ptr<std::uint8_t>(y);
          const float* m = stats.mean.ptr<float>(y);
          const float* sg = sigma.ptr<float>(y);
          for (int x = 0; x < width; ++x) {
            double v[3], big = 0;
            for (int c = 0; c < 3; ++c) {
              v[c] = std::fabs(p[3 * x + c] - m[3 * x + c]) / sg[3 * x + c];
              big = std::max(big, v[c]);
            }
            ++pixels;
            if (big >= 20) continue;
            ++background;
            z.insert(z.end(), v, v + 3);
          }
        }
        // A frame that is not mostly empty studio (lens cap, lights off) says nothing about noise.
        if (background * 2 < pixels || z.size() < 1000) continue;
        gains.push_back(Quantile(z, 0.5) / 0.6745);
      }
      std::sort(gains.begin(), gains.end());
      if (!gains.empty()) {
        const double gain = std::clamp(gains[(gains.size() - 1) / 2], 1.0, 10.0);  // lower median
        if (gain > 1.2) {  // the estimate reads ~10% high from edges and soft shadows
          res.options.stat.noise_gain = gain;
          res.notes.push_back(who + Fmt("the frames are %.2f times as noisy as the clean plate; sigma scaled", gain));
        }
        res.frame_noise_gain = gain;
      }
    }
    for (int round = 0; round < 8; ++round) {
      const KeyerModel model = KeyerModel::Build(camera, width, height, stats, res.options);
      double speck = 0;
      int used = 0;
      for (const cv::Mat& f : frames) {
        const KeyResult r = KeyFrame(model, f);
        if (!r.usable()) continue;
        speck += double(r.cleanup.pixels_removed) / (double(width) * height);
        ++used;
      }
      if (used == 0) break;
      res.frame_speckle_fraction = speck / used;
      if (res.frame_speckle_fraction <= o.max_speckle_fraction || res.options.stat.threshold >= o.max_threshold) break;
      const double t = std::min(o.max_threshold, res.options.stat.threshold * 1.15);
      res.notes.push_back(who + Fmt("frames speckle (%.1e of the image); threshold raised to %.2f sigma",
                                    res.frame_speckle_fraction, t));
      res.options.stat.threshold = t;
      res.options.stat.near_threshold = std::max(res.options.stat.near_threshold, t);
    }
  }
  const std::string check = res.options.Check();
  if (!check.empty()) throw InputError(who + "auto-tuning produced invalid options (" + check + ")");
  return res;
}

}  // namespace hullcap::keying
