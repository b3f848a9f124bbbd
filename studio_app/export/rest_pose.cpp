#include "studio_app/export/rest_pose.h"

#include "common/input_error.h"

#include <cmath>

namespace hullcap::exporting {

const char* RestPoseName(RestPose pose) {
  switch (pose) {
    case RestPose::kScan: return "scan";
    case RestPose::kTPose: return "tpose";
    case RestPose::kAPose: return "apose";
  }
  return "?";
}

RestPose ParseRestPose(const std::string& name) {
  for (RestPose p : {RestPose::kScan, RestPose::kTPose, RestPose::kAPose})
    if (name == RestPoseName(p)) return p;
  throw InputError("rest pose '" + name + "' is not one of tpose, apose, scan.");
}

RestPoseResult WithRestPose(const AnimationClip& clip, RestPose pose) {
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("rest pose: " + err);
  const std::size_t n = clip.joints.size();
  const Eigen::Vector3d up = clip.up.normalized();
  const Eigen::Vector3d left = up.cross(clip.forward).normalized();
  // Target bone direction per joint (zero = keep the scan orientation).
  std::vector<Eigen::Vector3d> target(n, Eigen::Vector3d::Zero());
  if (pose != RestPose::kScan) {
    const double down = pose == RestPose::kAPose ? 1.0 : 0.0;  // tan of the arms' angle below horizontal
    for (const char* side : {"Left", "Right"}) {
      const Eigen::Vector3d out = std::string(side) == "Left" ? left : Eigen::Vector3d(-left);
      for (const char* limb : {"Arm", "ForeArm", "Hand"}) {
        const int j = clip.Find(std::string(side) + limb);
        if (j >= 0) target[std::size_t(j)] = (out - down * up).normalized();
      }
      for (const char* limb : {"UpLeg", "Leg"}) {
        const int j = clip.Find(std::string(side) + limb);
        if (j >= 0) target[std::size_t(j)] = -up;
      }
    }
  }
  RestPoseResult res;
  res.clip = clip;
  std::vector<Eigen::Quaterniond> turn(n, Eigen::Quaterniond::Identity());
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d bone = clip.RestBoneVector(int(j));
    if (target[j].squaredNorm() > 0 && bone.norm() > 1e-9) turn[j] = Eigen::Quaterniond::FromTwoVectors(bone, target[j]);
    res.max_turn_deg = std::max(res.max_turn_deg, 2.0 * std::acos(std::min(1.0, std::abs(turn[j].w()))) * 180.0 / M_PI);
  }
  // New rest positions by forward kinematics of the rest turns.
  for (std::size_t j = 1; j < n; ++j) {
    const int q = clip.joints[j].parent;
    res.clip.joints[j].rest_position = res.clip.joints[std::size_t(q)].rest_position +
                                       turn[std::size_t(q)] * (clip.joints[j].rest_position - clip.joints[std::size_t(q)].rest_position);
  }
  for (std::size_t j = 0; j < n; ++j) {
    res.clip.joints[j].rest_end = res.clip.joints[j].rest_position + turn[j] * (clip.joints[j].rest_end - clip.joints[j].rest_position);
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.linear() = turn[j].toRotationMatrix();
    m.translation() = res.clip.joints[j].rest_position - m.linear() * clip.joints[j].rest_position;
    res.new_from_old.push_back(m);
  }
  for (ClipFrame& f : res.clip.frames) {
    if (!f.valid) {
      f.world_rotation.assign(n, Eigen::Quaterniond::Identity());
      continue;
    }
    for (std::size_t j = 0; j < n; ++j) f.world_rotation[j] = (f.world_rotation[j] * turn[j].conjugate()).normalized();
  }
  return res;
}

}  // namespace hullcap::exporting
