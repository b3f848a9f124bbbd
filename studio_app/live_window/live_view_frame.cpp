#include "studio_app/live_window/live_view_frame.h"

#include "skeleton/kinematic_model.h"

namespace hullcap::app {

LiveViewFrame MakeLiveViewFrame(const live::LiveFrame& f, const KinematicModel& model) {
  LiveViewFrame v;
  v.sequence = f.sequence;
  v.frame = f.frame;
  v.flagged = f.flagged;
  v.status = ToString(f.pose.fit.status);
  v.problem = !f.problem.empty() ? f.problem : f.pose.fit.reason;
  v.points = f.hull.result.surface.points;
  const auto& world = f.pose.fit.world_from_joint;
  for (int j = 0; j < model.JointCount() && j < int(world.size()); ++j) {
    const Eigen::Isometry3d& w = world[std::size_t(j)];
    v.joints.push_back(w.translation());
    v.bones.emplace_back(w.translation(), w * model.BoneEndLocal(j));
  }
  v.masks = f.silhouettes.masks;
  v.images = f.images;
  return v;
}

}  // namespace hullcap::app
