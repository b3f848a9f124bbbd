// Plausibility of a built template before it is called ok: a template that measures an impossible
// person is refused with the reason and what to do; one that is merely doubtful is accepted with a
// named warning (and the scan picture says so). Checks:
//  - bone_bounds: each limb bone within anthropometric bounds for the body's height (the survey
//    means of Winter's segment table +- about 4 standard deviations of adults); outside = refused;
//  - left_right: left and right upper arm, forearm, thigh and shin differ by more than
//    max_side_difference (warning) or refuse_side_difference (refused);
//  - joint_outside_hull: a joint centre that lies outside the hull by more than a voxel (warning;
//    refused beyond refuse_outside);
//  - unexplained_surface: the template does not explain the scan when many of a segment's surface
//    points lie nearer another, non-neighbouring bone than their own (warning).
#pragma once

#include "session/occupancy_io.h"
#include "skeleton/body_template.h"

#include <string>
#include <vector>

namespace hullcap {

struct TemplatePlausibilityOptions {
  // Limb bones as fractions of standing height: {min, max}.
  double upper_arm_min = 0.150, upper_arm_max = 0.225;
  double forearm_min = 0.115, forearm_max = 0.180;
  double thigh_min = 0.195, thigh_max = 0.295;
  double shin_min = 0.195, shin_max = 0.295;
  double max_side_difference = 0.02;     // metres: warn above
  double refuse_side_difference = 0.05;  // metres: refuse above
  double refuse_outside = 0.04;          // metres outside the hull: refuse above
  double max_unexplained = 0.10;         // fraction of a segment's surface points: warn above
  std::string Check() const;             // empty when valid, else a sentence naming the field
};

struct PlausibilityFinding {
  std::string check;    // "bone_bounds", "left_right", "joint_outside_hull", "unexplained_surface"
  std::string message;  // a sentence naming the bone, joint or segment and the figures
  bool refused = false;
};

struct TemplatePlausibility {
  std::vector<PlausibilityFinding> findings;
  bool refused() const;
  std::string RefusalReason() const;  // the refused findings' messages and what to do
};

// height: the performer's standing height (metres); hull: the scan hull the template was built from.
TemplatePlausibility CheckTemplatePlausibility(const BodyTemplate& body_template, double height, const OccupancyGrid& hull,
                                               const TemplatePlausibilityOptions& options = {});

}  // namespace hullcap
