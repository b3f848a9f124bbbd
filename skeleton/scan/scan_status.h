// Outcomes of building a body template from a scan hull. Every status but kOk is an expected bad
// outcome of a scan (the performer stood wrongly, the hull is cut off, ...): it comes with a sentence
// for the operator naming what failed, and no template is built.
#pragma once

namespace hullcap {

enum class ScanStatus {
  kOk,
  kEmptyHull,         // no occupied voxel (or only debris)
  kTwoPeople,         // a second large connected component beside the performer
  kTouchesBoundary,   // the body reaches a side or the top of the capture volume: it is cut off
  kImplausibleBody,   // not the size of a standing adult (too small, too short, too tall)
  kNotFacing,         // the frontal plane is not found, or the performer faces away from the scan direction
  kArmTouchesTorso,   // an arm is not held away from the torso in the frontal view
  kLegsTogether,      // no gap between the legs from the floor up to the crotch
  kFeatureNotFound,   // another silhouette feature (head, neck, hands, feet) could not be found
  kImplausibleTemplate,  // the template built would not be a plausible body (template_plausibility.h)
};

// "ok", "empty_hull", "two_people", "touches_boundary", "implausible_body", "not_facing",
// "arm_touches_torso", "legs_together", "feature_not_found", "implausible_template".
const char* ToString(ScanStatus status);

}  // namespace hullcap
