#include "skeleton/scan/scan_picture.h"

#include "common/atomic_file.h"
#include "common/image_codec.h"
#include "common/input_error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hullcap {

namespace {

cv::Scalar SegmentColour(int j) {
  static const cv::Scalar kColours[kHumanoidJointCount] = {
      {60, 60, 200},  {60, 140, 220}, {60, 200, 230}, {120, 220, 160}, {200, 200, 120}, {200, 120, 60},
      {230, 170, 90}, {250, 220, 160}, {160, 80, 200}, {200, 130, 230}, {240, 190, 250}, {60, 170, 60},
      {110, 210, 110}, {170, 240, 170}, {40, 110, 150}, {80, 150, 190}, {140, 200, 230}};
  return kColours[std::clamp(j, 0, kHumanoidJointCount - 1)];
}

}  // namespace

cv::Mat DrawScanPicture(const TemplateBuildResult& r, int scale) {
  scale = std::clamp(scale, 1, 8);
  const FrontalView& v = r.view;
  if (v.mask.empty()) {
    cv::Mat blank(200, 600, CV_8UC3, cv::Scalar(40, 40, 40));
    cv::putText(blank, r.ok() ? "no picture" : ToString(r.status), {10, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                {80, 80, 255}, 2);
    return blank;
  }
  cv::Mat img;
  cv::Mat grey;
  cv::cvtColor(v.mask / 255 * 150 + 40, grey, cv::COLOR_GRAY2BGR);
  cv::resize(grey, img, cv::Size(), scale, scale, cv::INTER_NEAREST);
  auto px = [&](double u, double vv) { return cv::Point(int(std::lround((u + 0.5) * scale)), int(std::lround((vv + 0.5) * scale))); };
  auto from_canonical = [&](const Eigen::Vector3d& c) { return px(v.U(c.x()), v.V(c.z())); };

  // Segmented surface: front-facing points in their segment's colour.
  const BodyTemplate& bt = r.body_template;
  if (r.ok()) {
    for (int i = 0; i < bt.surface.size(); ++i) {
      if (bt.surface.normals[i].cast<double>().dot(r.volume.forward) < 0.2) continue;
      const Eigen::Vector3d c = r.volume.FromWorld(bt.surface.positions[i].cast<double>());
      cv::circle(img, from_canonical(c), std::max(1, scale / 2), SegmentColour(bt.surface.segment[i]), cv::FILLED);
    }
  }
  const SilhouetteFeatures& f = r.features;
  // Outline, convexity defects.
  for (std::size_t i = 0; i < f.contour.size(); ++i)
    cv::circle(img, px(f.contour[i].x, f.contour[i].y), 0, {230, 230, 230}, 1);
  for (const ConvexityDefect& d : f.defects) {
    cv::line(img, px(d.start.x(), d.start.y()), px(d.end.x(), d.end.y()), {90, 90, 90}, 1);
    cv::line(img, px(d.start.x(), d.start.y()), px(d.far.x(), d.far.y()), {90, 90, 90}, 1);
    cv::line(img, px(d.end.x(), d.end.y()), px(d.far.x(), d.far.y()), {90, 90, 90}, 1);
  }
  // Features: yellow crosses.
  auto feature = [&](const Eigen::Vector2d& p) {
    cv::drawMarker(img, px(p.x(), p.y()), {0, 230, 255}, cv::MARKER_CROSS, 5 * scale, 2);
  };
  if (f.height_px > 0) {
    cv::rectangle(img, px(f.bbox.x - 0.5, f.bbox.y - 0.5), px(f.bbox.x + f.bbox.width - 0.5, f.bbox.y + f.bbox.height - 0.5),
                  {0, 160, 255}, 1);
    feature(f.head_top);
    feature(f.crotch);
    feature(f.neck[0]);
    feature(f.neck[1]);
    for (int s = 0; s < 2; ++s) {
      feature(f.armpit[s]);
      feature(f.shoulder_top[s]);
      feature(f.hand_tip[s]);
      feature(f.foot[s]);
    }
  }
  // Skeleton: bones as lines, joint centres as red dots.
  if (r.joints.ok) {
    const KinematicModel& m = bt.model;
    for (int i = 0; i < m.JointCount(); ++i) {
      const Eigen::Vector3d a = r.joints.joint[i];
      const int p = m.JointCount() == kHumanoidJointCount ? m.parent(i) : -1;
      if (p >= 0) cv::line(img, from_canonical(r.joints.joint[p]), from_canonical(a), {255, 255, 255}, 2);
    }
    const Eigen::Vector3d ends[5] = {r.joints.head_top, r.joints.hand_end[0], r.joints.hand_end[1], r.joints.toe[0],
                                     r.joints.toe[1]};
    const int from[5] = {int(HumanoidJoint::kHead), int(HumanoidJoint::kLeftHand), int(HumanoidJoint::kRightHand),
                         int(HumanoidJoint::kLeftFoot), int(HumanoidJoint::kRightFoot)};
    for (int e = 0; e < 5; ++e) cv::line(img, from_canonical(r.joints.joint[from[e]]), from_canonical(ends[e]), {255, 255, 255}, 1);
    for (int i = 0; i < kHumanoidJointCount; ++i) cv::circle(img, from_canonical(r.joints.joint[i]), 2 * scale, {40, 40, 255}, cv::FILLED);
  }
  // Caption.
  const std::string caption = r.doubtful() ? "scan accepted with warnings"
                              : r.ok()     ? "scan ok"
                                           : std::string("scan failed: ") + ToString(r.status);
  cv::putText(img, caption, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, r.ok() ? cv::Scalar(120, 255, 120) : cv::Scalar(80, 80, 255), 1);
  cv::putText(img, "(performer's right on the left)", {6, img.rows - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {200, 200, 200}, 1);
  return img;
}

void SaveScanPicture(const TemplateBuildResult& result, const std::string& path, int scale) {
  const std::vector<std::uint8_t> png = EncodePng(DrawScanPicture(result, scale), -1);
  WriteFileAtomically(path, png.data(), png.size());
}

}  // namespace hullcap
