#include "rigs/calibration/rig_comparison.h"

#include "common/input_error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hullcap {

std::string RigDifference::Summary() const {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "worst of %zu cameras: focal %.3f%%, principal point %.2f px, rotation %.3f deg, centre %.2f mm",
                cameras.size(), 100 * worst.focal_rel, worst.principal_px, worst.rotation_deg, 1000 * worst.centre_m);
  return buf;
}

RigDifference CompareRigs(const Rig& estimate, const Rig& reference) {
  RigDifference out;
  for (const Camera& ref : reference.cameras) {
    const int i = estimate.FindCamera(ref.name);
    if (i < 0) throw InputError("rig comparison: camera " + ref.name + " is missing from the calibrated rig");
    const Camera& e = estimate.cameras[i];
    CameraDifference d;
    d.name = ref.name;
    d.focal_rel = std::max(std::abs(e.fx() / ref.fx() - 1), std::abs(e.fy() / ref.fy() - 1));
    d.principal_px = std::hypot(e.cx() - ref.cx(), e.cy() - ref.cy());
    d.rotation_deg = Eigen::AngleAxisd(e.cam_from_world_R * ref.cam_from_world_R.transpose()).angle() * 180.0 /
                     3.14159265358979323846;
    d.centre_m = (e.Centre() - ref.Centre()).norm();
    out.worst.focal_rel = std::max(out.worst.focal_rel, d.focal_rel);
    out.worst.principal_px = std::max(out.worst.principal_px, d.principal_px);
    out.worst.rotation_deg = std::max(out.worst.rotation_deg, d.rotation_deg);
    out.worst.centre_m = std::max(out.worst.centre_m, d.centre_m);
    out.cameras.push_back(d);
  }
  return out;
}

}  // namespace hullcap
