#include "studio_app/stream/skeleton_stream_rig.h"

#include "common/input_error.h"
#include "studio_app/export/bone_frames.h"
#include "studio_app/export/tracked_clip.h"

#include <cstring>

namespace hullcap::stream {
namespace {

// FNV-1a over the encoded description (with id 0): the same skeleton always gets the same id.
std::uint32_t Digest(const std::vector<std::uint8_t>& bytes) {
  std::uint32_t h = 2166136261u;
  for (std::uint8_t b : bytes) h = (h ^ b) * 16777619u;
  return h == 0 ? 1 : h;
}

}  // namespace

std::string StreamRigOptions::Check() const {
  try {
    exporting::ParseRestPose(rest);
    exporting::LoadJointNameProfile(names);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

SkeletonStreamRig::SkeletonStreamRig(const KinematicModel& model, double fps, const StreamRigOptions& options)
    : model_(model), options_(options) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("stream rig: " + e);
  rest_ = exporting::ParseRestPose(options.rest);
  skeleton_ = exporting::TrackedClipSkeleton(model, fps);
  // The rig of the rest pose: a clip whose one frame is the rest (identity rotations).
  exporting::AnimationClip at_rest = skeleton_;
  exporting::ClipFrame rest_frame;
  rest_frame.root_position = skeleton_.joints[0].rest_position;
  rest_frame.world_rotation.assign(skeleton_.joints.size(), Eigen::Quaterniond::Identity());
  at_rest.frames.push_back(rest_frame);
  const exporting::ExportRig rig = exporting::MakeExportRig(at_rest, rest_, options.names);
  rest_frames_ = exporting::BoneRestFrames(rig.clip);
  description_.fps = float(fps);
  for (std::size_t j = 0; j < rig.clip.joints.size(); ++j) {
    const exporting::ClipJoint& cj = rig.clip.joints[j];
    StreamJoint sj;
    sj.name = cj.name;
    sj.parent = cj.parent;
    const Eigen::Vector3d offset =
        cj.parent < 0 ? cj.rest_position : Eigen::Vector3d(cj.rest_position - rig.clip.joints[std::size_t(cj.parent)].rest_position);
    sj.rest_offset = offset.cast<float>();
    sj.rest_rotation = Eigen::Quaternionf(rest_frames_[j].cast<float>()).normalized();
    sj.bone_length = float(rig.clip.RestBoneVector(int(j)).norm());
    if (!(sj.bone_length > 0)) sj.bone_length = 0.01f;  // a degenerate bone still gets a visible one
    description_.joints.push_back(sj);
  }
  description_.skeleton_id = Digest(EncodeSkeletonDescription(description_, 0));
}

SkeletonFrame SkeletonStreamRig::Pose(int frame, std::int64_t timestamp_ns, FrameStatus status,
                                      const std::vector<Eigen::Isometry3d>& world_from_joint) const {
  SkeletonFrame f;
  f.skeleton_id = description_.skeleton_id;
  f.frame = std::uint32_t(frame);
  f.timestamp_ns = timestamp_ns;
  f.status = status;
  if (status == FrameStatus::kFailed) return f;
  if (int(world_from_joint.size()) != model_.JointCount())
    throw InputError("stream rig: frame " + std::to_string(frame) + " has " + std::to_string(world_from_joint.size()) +
                     " joint placements for a skeleton of " + std::to_string(model_.JointCount()) + ".");
  // The export's own path for one frame: derived joints, rest pose and names (export_rig.h).
  exporting::AnimationClip clip = skeleton_;
  clip.frames.push_back(exporting::TrackedClipFrame(model_, frame, world_from_joint));
  const exporting::ExportRig rig = exporting::MakeExportRig(clip, rest_, options_.names);
  const exporting::ClipFrame& cf = rig.clip.frames[0];
  const std::vector<Eigen::Vector3d> positions = rig.clip.JointPositions(cf);
  const std::vector<Eigen::Matrix3d> frames = exporting::BoneFramesAt(cf, rest_frames_);
  f.joints.resize(positions.size());
  for (std::size_t j = 0; j < positions.size(); ++j) {
    f.joints[j].position = positions[j].cast<float>();
    f.joints[j].rotation = Eigen::Quaternionf(Eigen::Quaterniond(frames[j]).normalized().cast<float>());
  }
  return f;
}

SkeletonFrame SkeletonStreamRig::Frame(int frame, std::int64_t timestamp_ns, const FrameFit& fit) const {
  const bool has_pose = fit.status != FitStatus::kFailed && int(fit.world_from_joint.size()) == model_.JointCount();
  if (!has_pose) return Pose(frame, timestamp_ns, FrameStatus::kFailed, {});
  return Pose(frame, timestamp_ns, fit.status == FitStatus::kOk ? FrameStatus::kOk : FrameStatus::kPoor,
              fit.world_from_joint);
}

}  // namespace hullcap::stream
