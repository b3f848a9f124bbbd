#include "studio_app/export/tracked_clip.h"

namespace hullcap::exporting {

AnimationClip TrackedClipSkeleton(const KinematicModel& km, double fps) {
  AnimationClip clip;
  clip.fps = fps;
  clip.forward = km.world_from_fixed_neutral(0).linear().col(0);  // the root's X: the performer's front
  for (int j = 0; j < km.JointCount(); ++j) {
    ClipJoint cj;
    cj.name = km.name(j);
    cj.parent = km.parent(j);
    cj.rest_position = km.world_from_fixed_neutral(j).translation();
    cj.rest_end = km.world_from_fixed_neutral(j) * km.BoneEndLocal(j);
    clip.joints.push_back(cj);
  }
  return clip;
}

ClipFrame TrackedClipFrame(const KinematicModel& km, int frame, const std::vector<Eigen::Isometry3d>& world_from_joint) {
  ClipFrame cf;
  cf.frame = frame;
  cf.root_position = world_from_joint[0].translation();
  for (int j = 0; j < km.JointCount(); ++j)
    cf.world_rotation.emplace_back(world_from_joint[std::size_t(j)].linear() *
                                   km.world_from_fixed_neutral(j).linear().transpose());
  return cf;
}

}  // namespace hullcap::exporting
