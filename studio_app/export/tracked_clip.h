// The tracked skeleton as the exporters' plain types: the clip's joints from the template's
// kinematic model (names, parents, rest = the scan pose) and one clip frame from a tracked pose.
// The motion export and the skeleton stream (studio_app/stream/) both start from these, so a
// streamed rig and an exported one are the same rig.
#pragma once

#include "skeleton/kinematic_model.h"
#include "studio_app/export/animation_clip.h"

#include <Eigen/Geometry>

#include <vector>

namespace hullcap::exporting {

// The clip's joints (hullcap names, rest positions and bone ends of the neutral pose), the
// performer's forward (the root's X) and `fps`; no frames.
AnimationClip TrackedClipSkeleton(const KinematicModel& model, double fps);

// A valid clip frame from the world placement of every joint (FrameFit::world_from_joint):
// the root's position and every joint's world_from_rest rotation. world_from_joint must hold one
// placement per joint of the model.
ClipFrame TrackedClipFrame(const KinematicModel& model, int frame, const std::vector<Eigen::Isometry3d>& world_from_joint);

}  // namespace hullcap::exporting
