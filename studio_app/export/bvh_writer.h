// BVH export (docs/formats.md "BVH"): Y up, centimetres, as Blender, MotionBuilder and Maya expect.
//
// Axis mapping from the world (Z up, metres): bvh = 100 * (x, z, -y). The rest pose is the clip's
// rest pose with every joint's axes aligned with the BVH axes, so OFFSETs are rest bone vectors.
// Channels: the root has Xposition Yposition Zposition Zrotation Xrotation Yrotation; every other joint
// Zrotation Xrotation Yrotation (R = Rz * Rx * Ry, degrees). A joint's channel rotation is its world
// rotation relative to its parent's: Q_j = W_parent^-1 * W_j (in BVH axes).
#pragma once

#include "studio_app/export/animation_clip.h"

#include <string>

namespace hullcap::exporting {

struct BvhOptions {
  // Frames flagged invalid by tracking: true = keep the last valid pose (the file stays continuous),
  // false = write them as tracked.
  bool hold_invalid_frames = true;
  int decimals = 4;
};

std::string BvhText(const AnimationClip& clip, const BvhOptions& options = {});
// Writes atomically; throws InputError naming the file (or the clip's problem).
void WriteBvh(const AnimationClip& clip, const std::string& path, const BvhOptions& options = {});

// Euler angles (degrees) of R = Rz(z) * Rx(x) * Ry(y); returns (z, x, y).
Eigen::Vector3d EulerZXYDegrees(const Eigen::Matrix3d& R);

}  // namespace hullcap::exporting
