// Functional joint centres: the personal template's joints moved to where the performer's
// segments really rotate about each other, from a short range-of-motion trial (or frames of a
// performance), as marker systems do with SCoRE (Ehrig et al. 2006).
//
// Every trial frame is fitted with the template as it is (hierarchical ICP, hierarchical_icp.h);
// then each segment is fitted again on its own, free in 6 DOF, to the hull points it explains, so
// its motion is the data's and not the skeleton's. For a joint between parent P and child C, the
// centre c (in the scan pose) is the point both segments carry to the same place in every frame:
//   minimise  sum_t | M_P,t c - M_C,t c |^2,
// linear in c. Directions the trial does not determine (a hinge's axis: a knee only bends) keep the
// template's coordinate; a joint that hardly moved keeps its centre. The template is then rebuilt
// with the new centres (bone lengths follow), its surface and segmentation unchanged.
#pragma once

#include "icp/hierarchical_icp.h"
#include "icp/icp_model.h"
#include "skeleton/body_template.h"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hullcap {

struct FunctionalJointOptions {
  FrameFitOptions fit;       // the trial's frames fitted with the template as it is
  IcpModelOptions model;
  // The free fit of each segment from its fitted placement: short gates, it only corrects.
  IcpSchedule segment = [] {
    IcpSchedule s;
    s.start_distance = 0.04;
    s.end_distance = 0.015;
    s.shrink = 0.8;
    s.max_iterations = 20;
    s.max_samples = 200;
    s.max_data_points = 200;
    return s;
  }();
  double label_distance = 0.04;     // metres: a hull point is a segment's when nearest its posed points, within this
  double min_range_deg = 20;        // a joint turning less than this over the trial keeps its centre
  double determined_share = 0.05;   // directions whose information is below this share of the largest keep the template's coordinate
  double max_standard_error = 0.005;  // metres: so do directions the trial fixes less well than this (the fit's standard error)
  double max_move = 0.08;           // metres: a centre that would move farther is kept (and said so)
  bool hip_width_from_scan = true;  // the hips keep the scan's position across the body (the trial sets the rest)
  bool hinge_axis_from_scan = true; // one-axis hinges (elbows, knees) keep the scan's position along their axis
  double min_segment_inliers = 0.6; // a segment's free fit matching less than this of its samples is not used in that frame
  int min_frames = 8;               // frames a joint needs (fitted, both segments' free fits usable)
  std::string Check() const;        // empty when valid, else a sentence naming the field
};

// One trial frame's hull surface (world metres, unit outward normals).
struct TrialFrame {
  int frame = 0;
  std::vector<Eigen::Vector3f> points, normals;
};

struct FunctionalJoint {
  int joint = 0;                     // humanoid joint index (the child segment's joint)
  std::string name;
  bool moved = false;                // the centre was refined
  std::string note;                  // why it was kept, when not moved
  Eigen::Vector3d before = Eigen::Vector3d::Zero(), after = Eigen::Vector3d::Zero();  // scan-pose world
  double distance = 0;               // |after - before|, metres
  double rms_before = 0, rms_after = 0;  // metres: RMS of |M_P c - M_C c| over the frames used
  double range_deg = 0;              // largest rotation of the child relative to the parent over the trial
  int determined_axes = 0;           // 0..3 directions the trial determined
  int frames = 0;
};

struct FunctionalJointResult {
  BodyTemplate body_template;        // the refined template (the input where nothing moved)
  std::vector<FunctionalJoint> joints;
  std::vector<double> bone_before, bone_after;  // per humanoid joint, metres
  int frames_total = 0, frames_fitted = 0;       // trial frames, and those fitted (ok or poor, not failed)
  double inlier_before = 0, inlier_after = 0;    // mean inlier ratio of the trial's fits, before and after
  double seconds = 0;
  std::string Summary() const;       // a table: per joint how far it moved, the fit before and after
};

// Throws InputError for invalid options or a template that fails BodyTemplate::Check(); a trial that
// cannot refine anything (too few frames fitted) returns the template unchanged with the reason in
// every joint's note. progress(done, total) after each frame's fit.
FunctionalJointResult RefineJointCentres(const BodyTemplate& seed, const std::vector<TrialFrame>& frames,
                                         const FunctionalJointOptions& options = {},
                                         const std::function<void(int, int)>& progress = nullptr);

}  // namespace hullcap
