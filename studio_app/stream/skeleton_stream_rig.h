// The streamed rig: the export's animation rig (export_rig.h: clavicles and toes, the chosen rest
// pose, a joint-name profile) with Blender-convention joint frames (bone_frames.h), so that an
// armature built from the stream's description is the one the FBX and glTF exports hold and a
// joint streamed at a frame is where those exports put it.
#pragma once

#include "icp/hierarchical_icp.h"
#include "skeleton/kinematic_model.h"
#include "studio_app/export/export_rig.h"
#include "studio_app/stream/skeleton_stream_format.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::stream {

struct StreamRigOptions {
  std::string rest = "tpose";     // rest pose of the description: tpose, apose or scan (rest_pose.h)
  std::string names = "hullcap";  // joint-name profile: hullcap, mixamo, humanik or unreal
  std::string Check() const;      // empty when valid, else a sentence naming the field
};

class SkeletonStreamRig {
 public:
  // Throws InputError for bad options or a model the export rig refuses.
  SkeletonStreamRig(const KinematicModel& model, double fps, const StreamRigOptions& options = {});

  // The skeleton description (its skeleton_id is a digest of its content).
  const SkeletonDescription& description() const { return description_; }
  // One stream frame from a tracked fit: the rig's joints at the fit's pose when it has one (ok or
  // poor), no joints with status failed otherwise.
  SkeletonFrame Frame(int frame, std::int64_t timestamp_ns, const FrameFit& fit) const;
  // The same from the world placement of every tracked joint.
  SkeletonFrame Pose(int frame, std::int64_t timestamp_ns, FrameStatus status,
                     const std::vector<Eigen::Isometry3d>& world_from_joint) const;

 private:
  KinematicModel model_;  // a copy: the rig outlives whatever it was built from
  StreamRigOptions options_;
  exporting::RestPose rest_;
  exporting::AnimationClip skeleton_;           // the tracked clip's joints (no frames)
  std::vector<Eigen::Matrix3d> rest_frames_;     // per rig joint, bone_frames.h
  SkeletonDescription description_;
};

}  // namespace hullcap::stream
