#include "skeleton/scan/silhouette_features.h"

#include "common/input_error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hullcap {

namespace {

std::string Cm(double metres) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(0);
  s << metres * 100.0;
  return s.str() + " cm";
}

// A background interval of a row: [u0, u1] with whether body pixels bound it on the left (lower u)
// and on the right.
struct Gap {
  int u0 = 0, u1 = -1;
  bool bounded_low = false, bounded_high = false;
  bool Interior() const { return bounded_low && bounded_high; }
  double Centre() const { return 0.5 * (u0 + u1); }
};

class Rows {
 public:
  explicit Rows(const cv::Mat& mask) : cols_(mask.cols), runs_(mask.rows) {
    for (int v = 0; v < mask.rows; ++v) {
      const std::uint8_t* p = mask.ptr<std::uint8_t>(v);
      for (int u = 0; u < mask.cols;) {
        if (!p[u]) {
          ++u;
          continue;
        }
        int e = u;
        while (e + 1 < mask.cols && p[e + 1]) ++e;
        runs_[v].push_back({v, u, e});
        u = e + 1;
      }
    }
  }
  int rows() const { return int(runs_.size()); }
  const std::vector<RowRun>& Runs(int v) const { return runs_[v]; }
  std::vector<Gap> Gaps(int v) const {
    std::vector<Gap> out;
    const std::vector<RowRun>& r = runs_[v];
    if (r.empty()) return {{0, cols_ - 1, false, false}};
    if (r.front().u0 > 0) out.push_back({0, r.front().u0 - 1, false, true});
    for (std::size_t i = 0; i + 1 < r.size(); ++i) out.push_back({r[i].u1 + 1, r[i + 1].u0 - 1, true, true});
    if (r.back().u1 < cols_ - 1) out.push_back({r.back().u1 + 1, cols_ - 1, true, false});
    return out;
  }
  // The gap of row v overlapping [u0, u1] most (4-connected background), or false.
  bool Follow(int v, int u0, int u1, Gap* out) const {
    int best = 0;
    for (const Gap& g : Gaps(v)) {
      const int overlap = std::min(u1, g.u1) - std::max(u0, g.u0) + 1;
      if (overlap > best) best = overlap, *out = g;
    }
    return best > 0;
  }
  // The run containing column u, or else the nearest one; false for an empty row.
  bool RunAt(int v, double u, RowRun* out) const {
    double best = 1e18;
    for (const RowRun& r : runs_[v]) {
      const double d = u < r.u0 ? r.u0 - u : (u > r.u1 ? u - r.u1 : 0.0);
      if (d < best) best = d, *out = r;
    }
    return best < 1e18;
  }
  // The run starting right after column u (side 0, higher u) or ending right before it (side 1).
  bool RunBeside(int v, int gap_u0, int gap_u1, int side, RowRun* out) const {
    for (const RowRun& r : runs_[v]) {
      if (side == 0 && r.u0 == gap_u1 + 1) return *out = r, true;
      if (side == 1 && r.u1 == gap_u0 - 1) return *out = r, true;
    }
    return false;
  }

 private:
  int cols_;
  std::vector<std::vector<RowRun>> runs_;
};

}  // namespace

std::string SilhouetteFeatureOptions::Check() const {
  if (!(pixel > 0)) return "pixel must be positive.";
  auto frac = [](double f) { return f > 0 && f < 1; };
  if (!frac(shin_probe_height)) return "shin_probe_height must be a fraction of height in (0, 1).";
  if (!frac(min_crotch_height) || min_crotch_height <= shin_probe_height)
    return "min_crotch_height must be a fraction in (0, 1) above shin_probe_height.";
  if (!(min_feet_gap_height >= 0 && min_feet_gap_height < shin_probe_height))
    return "min_feet_gap_height must be in [0, shin_probe_height).";
  if (!frac(arm_band_top)) return "arm_band_top must be a fraction of height in (0, 1).";
  if (!frac(min_armpit_height) || min_armpit_height >= arm_band_top)
    return "min_armpit_height must be a fraction in (0, 1) below arm_band_top.";
  if (!(min_defect_depth >= 0)) return "min_defect_depth must not be negative.";
  return "";
}

SilhouetteFeatures FindSilhouetteFeatures(const cv::Mat& mask_in, const SilhouetteFeatureOptions& o) {
  if (const std::string p = o.Check(); !p.empty()) throw InputError("silhouette feature options: " + p);
  if (mask_in.empty() || mask_in.type() != CV_8UC1)
    throw InputError("frontal silhouette: expected a non-empty 8-bit single-channel mask.");
  SilhouetteFeatures f;
  auto fail = [&f](ScanStatus s, const std::string& why) {
    f.status = s;
    f.reason = why;
    return f;
  };

  // The largest 8-connected blob only.
  cv::Mat labels, stats, centroids;
  const int nlab = cv::connectedComponentsWithStats(mask_in != 0, labels, stats, centroids, 8, CV_32S);
  if (nlab < 2) return fail(ScanStatus::kEmptyHull, "The frontal silhouette of the scan is empty.");
  int best = 1;
  for (int l = 2; l < nlab; ++l)
    if (stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = l;
  const cv::Mat mask = (labels == best);
  f.bbox = cv::Rect(stats.at<int>(best, cv::CC_STAT_LEFT), stats.at<int>(best, cv::CC_STAT_TOP),
                    stats.at<int>(best, cv::CC_STAT_WIDTH), stats.at<int>(best, cv::CC_STAT_HEIGHT));
  const Rows rows(mask);
  f.top_row = f.bbox.y;
  f.bottom_row = f.bbox.y + f.bbox.height - 1;
  f.height_px = f.bbox.height;
  const double H = f.height_px * o.pixel;  // metres
  auto row_at = [&](double fraction) {
    return std::clamp(int(std::lround(f.RowOfHeight(fraction * H, o.pixel))), f.top_row, f.bottom_row);
  };
  auto height_of = [&](double v) { return f.HeightOfRow(v, o.pixel); };

  // Outline, convex hull and its defects (OpenCV), for the cross-check and the picture.
  {
    std::vector<std::vector<cv::Point>> contours;
    cv::Mat m = mask.clone();
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    std::size_t big = 0;
    for (std::size_t c = 1; c < contours.size(); ++c)
      if (cv::contourArea(contours[c]) > cv::contourArea(contours[big])) big = c;
    if (!contours.empty()) {
      f.contour = contours[big];
      std::vector<int> hull;
      cv::convexHull(f.contour, hull, false, false);
      std::sort(hull.begin(), hull.end());
      hull.erase(std::unique(hull.begin(), hull.end()), hull.end());
      if (hull.size() > 3 && f.contour.size() > 3) {
        std::vector<cv::Vec4i> defects;
        try {
          cv::convexityDefects(f.contour, hull, defects);
        } catch (const cv::Exception&) {
          f.warnings.push_back("The silhouette's convexity defects could not be computed (a self-touching outline).");
        }
        for (const cv::Vec4i& d : defects) {
          const double depth = d[3] / 256.0;
          if (depth * o.pixel < o.min_defect_depth) continue;
          auto P = [&](int i) { return Eigen::Vector2d(f.contour[i].x, f.contour[i].y); };
          f.defects.push_back({P(d[0]), P(d[1]), P(d[2]), depth});
        }
      }
    }
  }

  // Head: the mean column of the top 6 % of the body.
  {
    double su = 0, n = 0;
    const int last = std::min(f.bottom_row, f.top_row + int(std::lround(0.06 * f.height_px)));
    for (int v = f.top_row; v <= last; ++v)
      for (const RowRun& r : rows.Runs(v)) su += 0.5 * (r.u0 + r.u1) * r.Width(), n += r.Width();
    f.head_centre_u = su / std::max(1.0, n);
    f.head_top = Eigen::Vector2d(f.head_centre_u, f.top_row - 0.5);
  }

  // Crotch: the gap between the legs, followed from the shins upward, and down to the feet.
  {
    const int probe = row_at(o.shin_probe_height);
    Gap start{0, 0, false, false};
    double best_d = 1e18;
    for (const Gap& g : rows.Gaps(probe))
      if (g.Interior() && std::abs(g.Centre() - f.head_centre_u) < best_d) best_d = std::abs(g.Centre() - f.head_centre_u), start = g;
    if (!start.Interior())
      return fail(ScanStatus::kLegsTogether, "The legs are together: there is no gap between them at the shins (" +
                                                 Cm(o.shin_probe_height * H) +
                                                 " up). Ask the performer to stand with the feet apart, about hip-wide.");
    std::vector<RowRun> up{{probe, start.u0, start.u1}};
    Gap g = start;
    for (int v = probe - 1; v >= f.top_row; --v) {
      Gap next;
      if (!rows.Follow(v, g.u0, g.u1, &next) || !next.Interior()) break;
      g = next;
      up.push_back({v, g.u0, g.u1});
    }
    const RowRun& top = up.back();
    f.crotch = Eigen::Vector2d(top.Centre(), top.v - 0.5);
    const double crotch_h = height_of(top.v - 0.5);
    if (crotch_h < o.min_crotch_height * H)
      return fail(ScanStatus::kLegsTogether,
                  "The legs are together: the gap between them closes " + Cm(crotch_h) +
                      " above the floor, below the crotch (expected above " + Cm(o.min_crotch_height * H) +
                      "). Ask the performer to stand with the legs apart so the thighs do not touch.");
    std::vector<RowRun> down;
    g = start;
    int lowest = probe;
    for (int v = probe + 1; v <= f.bottom_row; ++v) {
      Gap next;
      if (!rows.Follow(v, g.u0, g.u1, &next) || !next.Interior()) break;
      g = next;
      down.push_back({v, g.u0, g.u1});
      lowest = v;
    }
    if (height_of(lowest + 0.5) > o.min_feet_gap_height * H + o.pixel)
      return fail(ScanStatus::kLegsTogether, "The feet are together: the gap between the legs closes " +
                                                 Cm(height_of(lowest + 0.5)) +
                                                 " above the floor. Ask the performer to stand with the feet apart.");
    std::reverse(up.begin(), up.end());
    f.leg_gap = up;
    f.leg_gap.insert(f.leg_gap.end(), down.begin(), down.end());
    for (const RowRun& gr : f.leg_gap)
      for (int side = 0; side < 2; ++side) {
        RowRun leg;
        if (rows.RunBeside(gr.v, gr.u0, gr.u1, side, &leg)) f.leg_rows[side].push_back(leg);
      }
    for (int side = 0; side < 2; ++side) {
      if (f.leg_rows[side].empty())
        return fail(ScanStatus::kFeatureNotFound, "The legs could not be found beside the gap between them.");
      const RowRun& last = f.leg_rows[side].back();
      f.foot[side] = Eigen::Vector2d(last.Centre(), last.v + 0.5);
    }
  }

  // Arms: the gap between each arm and the torso.
  const double mid_u = f.crotch.x();
  const double crotch_h = height_of(f.crotch.y());
  for (int side = 0; side < 2; ++side) {
    const char* name = side == 0 ? "left" : "right";
    const int band_bottom = row_at(std::max(crotch_h / H + 0.03, 0.40));
    const int band_top = row_at(o.arm_band_top);
    Gap seed{0, 0, false, false};
    int seed_row = -1;
    for (int v = band_bottom; v >= band_top && seed_row < 0; --v) {
      RowRun body;
      if (!rows.RunAt(v, mid_u, &body)) continue;
      for (const Gap& g : rows.Gaps(v)) {
        if (!g.Interior()) continue;
        if ((side == 0 && g.u0 == body.u1 + 1) || (side == 1 && g.u1 == body.u0 - 1)) {
          seed = g;
          seed_row = v;
          break;
        }
      }
    }
    const std::string advice = " Ask the performer to hold the arms 30 to 45 degrees away from the body.";
    if (seed_row < 0)
      return fail(ScanStatus::kArmTouchesTorso, std::string("The ") + name +
                                                    " arm touches the torso: no gap between them in the frontal view "
                                                    "between the hips and the shoulders." + advice);
    std::vector<RowRun> gap_rows{{seed_row, seed.u0, seed.u1}};
    Gap g = seed;
    for (int v = seed_row - 1; v >= f.top_row; --v) {
      Gap next;
      if (!rows.Follow(v, g.u0, g.u1, &next)) break;
      if (!next.Interior())
        return fail(ScanStatus::kArmTouchesTorso, std::string("The ") + name +
                                                      " arm could not be followed up to the shoulder in the frontal view." +
                                                      advice);
      g = next;
      gap_rows.push_back({v, g.u0, g.u1});
    }
    std::reverse(gap_rows.begin(), gap_rows.end());
    const RowRun& pit = gap_rows.front();
    f.armpit[side] = Eigen::Vector2d(pit.Centre(), pit.v - 0.5);
    const double pit_h = height_of(pit.v - 0.5);
    if (pit_h < o.min_armpit_height * H)
      return fail(ScanStatus::kArmTouchesTorso,
                  std::string("The ") + name + " arm touches the torso: the gap between them closes " + Cm(pit_h) +
                      " above the floor, well below the armpit (expected above " + Cm(o.min_armpit_height * H) + ")." +
                      advice);
    g = seed;
    bool free_end = false;
    for (int v = seed_row + 1; v <= f.bottom_row; ++v) {
      Gap next;
      if (!rows.Follow(v, g.u0, g.u1, &next)) {
        return fail(ScanStatus::kArmTouchesTorso, std::string("The ") + name + " hand or forearm touches the body " +
                                                      Cm(height_of(v)) + " above the floor." + advice);
      }
      const bool outward_open = side == 0 ? !next.bounded_high : !next.bounded_low;
      if (outward_open) {
        free_end = true;
        break;
      }
      g = next;
      gap_rows.push_back({v, g.u0, g.u1});
    }
    if (!free_end)
      return fail(ScanStatus::kArmTouchesTorso, std::string("The ") + name + " hand is not free of the body." + advice);
    f.arm_gap[side] = gap_rows;
    for (const RowRun& gr : gap_rows) {
      RowRun arm;
      if (rows.RunBeside(gr.v, gr.u0, gr.u1, side, &arm)) f.arm_rows[side].push_back(arm);
    }
    if (f.arm_rows[side].size() < 4)
      return fail(ScanStatus::kFeatureNotFound, std::string("The ") + name + " arm is too short in the frontal view.");
    // Hand tip: the arm pixel farthest along the arm's direction from the armpit.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double n = 0;
    const std::vector<RowRun>& ar = f.arm_rows[side];
    for (std::size_t i = ar.size() / 2; i < ar.size(); ++i) mean += Eigen::Vector2d(ar[i].Centre(), ar[i].v), n += 1;
    const Eigen::Vector2d dir = (mean / n - f.armpit[side]).normalized();
    double far = -1e18;
    for (const RowRun& r : ar)
      for (int u = r.u0; u <= r.u1; ++u) {
        const double t = (Eigen::Vector2d(u, r.v) - f.armpit[side]).dot(dir);
        if (t > far) far = t, f.hand_tip[side] = Eigen::Vector2d(u, r.v) + 0.5 * dir;
      }
    // Shoulder top: the outline above the armpit.
    const int cu = int(std::lround(pit.Centre()));
    int top = -1;
    for (int v = f.top_row; v <= pit.v && top < 0; ++v)
      if (mask.at<std::uint8_t>(v, cu)) top = v;
    f.shoulder_top[side] = Eigen::Vector2d(cu, (top < 0 ? pit.v : top) - 0.5);
  }

  // Neck: the narrowest central run between the head and the armpits.
  {
    const int first = f.top_row + int(std::lround(0.08 * f.height_px));
    const int last = int(std::floor(std::min(f.armpit[0].y(), f.armpit[1].y())));
    int best_w = 1 << 30;
    for (int v = first; v <= last; ++v) {
      RowRun r;
      if (!rows.RunAt(v, f.head_centre_u, &r)) continue;
      if (r.Width() < best_w) {
        best_w = r.Width();
        f.neck_row = v;
        f.neck[0] = Eigen::Vector2d(r.u1 + 0.5, v);
        f.neck[1] = Eigen::Vector2d(r.u0 - 0.5, v);
      }
    }
    if (best_w == (1 << 30)) return fail(ScanStatus::kFeatureNotFound, "The neck could not be found in the frontal view.");
  }

  // Cross-check with the convexity defects: the crotch and armpits are deep defects.
  auto near_defect = [&](const Eigen::Vector2d& p) {
    for (const ConvexityDefect& d : f.defects)
      if ((d.far - p).norm() * o.pixel < 0.04) return true;
    return false;
  };
  if (!f.defects.empty()) {
    if (!near_defect(f.crotch)) f.warnings.push_back("The crotch is not at a convexity defect of the outline.");
    for (int side = 0; side < 2; ++side)
      if (!near_defect(f.armpit[side]))
        f.warnings.push_back(std::string("The ") + (side == 0 ? "left" : "right") +
                             " armpit is not at a convexity defect of the outline.");
  }
  return f;
}

}  // namespace hullcap
