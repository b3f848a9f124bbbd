// Feature points on the frontal silhouette of a scan (hierarchical-ICP paper, section 2.2, Fig. 4):
// top of the head, neck, armpits, shoulder tops, hand tips, crotch, feet and the bounding box, found
// by scanline analysis of the binary picture, with OpenCV's outer contour, convex hull and
// convexity defects as a cross-check and for the scan picture.
//
// Scanlines: each row of the picture is a list of runs of body pixels. The gap between the legs is
// followed upward from the shins, row by row through overlapping background intervals, until it
// closes: its top is the crotch. The gap between an arm and the torso is found in a band of rows
// above the crotch and followed upward to its top (the armpit) and downward until the arm's run
// ends in free space (the hand is free). A gap that does not exist, closes too low, or closes
// below the armpit before the hand is free, is a scan that cannot be used: arms touching the
// torso, legs together. Sides: index 0 is the performer's left (high columns), 1 their right.
#pragma once

#include "skeleton/scan/scan_status.h"

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <array>
#include <string>
#include <vector>

namespace hullcap {

struct SilhouetteFeatureOptions {
  double pixel = 0.005;              // metres per pixel (the scan's voxel size)
  double shin_probe_height = 0.12;   // fraction of height: where the gap between the legs is first looked for
  double min_crotch_height = 0.38;   // fraction of height: a gap between the legs that closes lower = legs together
  double min_feet_gap_height = 0.03; // fraction of height: the leg gap must reach down to this height (feet apart)
  double arm_band_top = 0.85;        // fraction of height: the arm-torso gap is looked for below this
  double min_armpit_height = 0.62;   // fraction of height: an arm-torso gap that closes lower = arm against the torso
  double min_defect_depth = 0.02;    // metres: convexity defects kept for the cross-check and the picture
  std::string Check() const;
};

// A run of body pixels in one row, [u0, u1] inclusive.
struct RowRun {
  int v = 0, u0 = 0, u1 = 0;
  double Centre() const { return 0.5 * (u0 + u1); }
  int Width() const { return u1 - u0 + 1; }
};

struct ConvexityDefect {
  Eigen::Vector2d start, end, far;  // pixels
  double depth = 0;                 // pixels
};

struct SilhouetteFeatures {
  ScanStatus status = ScanStatus::kOk;
  std::string reason;
  std::vector<std::string> warnings;

  // Pixel coordinates (u right, v down; pixel centres at integers). Points on the outline lie on
  // the boundary between body and background pixels (half a pixel from a body pixel's centre).
  int top_row = 0, bottom_row = 0;       // first and last rows with body pixels
  cv::Rect bbox;                         // of the body pixels
  double height_px = 0;                  // bottom_row - top_row + 1
  Eigen::Vector2d head_top = Eigen::Vector2d::Zero();
  double head_centre_u = 0;              // mean column of the head's top rows
  int neck_row = 0;                      // narrowest row of the central run between head and shoulders
  Eigen::Vector2d neck[2];               // its outline points, left and right side
  Eigen::Vector2d crotch = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, 2> armpit, shoulder_top, hand_tip, foot;
  std::array<std::vector<RowRun>, 2> arm_rows;  // the arm's run per row, armpit to hand tip
  std::array<std::vector<RowRun>, 2> leg_rows;  // the leg's run per row, crotch to floor (next to the gap)
  std::vector<RowRun> leg_gap;                  // background between the legs, per row (the gap itself)
  std::array<std::vector<RowRun>, 2> arm_gap;   // background between arm and torso, per row

  std::vector<cv::Point> contour;               // outer contour (OpenCV), pixel centres
  std::vector<ConvexityDefect> defects;         // deeper than min_defect_depth

  bool ok() const { return status == ScanStatus::kOk; }
  // Row of a height above the floor (metres), and the height of a row's centre.
  double RowOfHeight(double h, double pixel) const { return bottom_row + 0.5 - h / pixel; }
  double HeightOfRow(double v, double pixel) const { return (bottom_row + 0.5 - v) * pixel; }
};

// mask: CV_8UC1, non-zero = body; the largest 8-connected blob is analysed. Throws InputError for
// bad options or a mask of the wrong type; an unusable silhouette is a status with a reason.
SilhouetteFeatures FindSilhouetteFeatures(const cv::Mat& mask, const SilhouetteFeatureOptions& options = {});

}  // namespace hullcap
