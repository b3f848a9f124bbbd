// How far a calibrated rig is from a reference (e.g. the simulator's true rig), camera by camera, in
// the world frame both share (no alignment): focal length, principal point, rotation, centre.
#pragma once

#include "rigs/rig.h"

#include <string>
#include <vector>

namespace hullcap {

struct CameraDifference {
  std::string name;
  double focal_rel = 0;        // max(|fx/fx_ref - 1|, |fy/fy_ref - 1|)
  double principal_px = 0;     // distance between principal points, pixels
  double rotation_deg = 0;     // angle of R · R_ref^T, degrees
  double centre_m = 0;         // distance between camera centres, metres
};

struct RigDifference {
  std::vector<CameraDifference> cameras;  // reference order, matched by name
  CameraDifference worst;                  // per-field maxima (name empty)
  std::string Summary() const;
};

// Throws InputError if a reference camera is missing from `estimate`.
RigDifference CompareRigs(const Rig& estimate, const Rig& reference);

}  // namespace hullcap
