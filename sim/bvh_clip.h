// A motion-capture clip read from a BVH file (Biovision hierarchy): the joint tree with its offsets,
// channels and end sites, and the per-frame channel values. Plain data in the file's own axes and
// units; sim/mocap_retarget.h puts it onto the simulated performer (docs/simulator.md, "Motion
// capture").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace hullcap::sim {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };
const char* BvhChannelName(BvhChannel c);  // "Xposition", ..., "Zrotation"

struct BvhJoint {
  std::string name;
  int parent = -1;                                   // index into BvhClip::joints; -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // from the parent joint, parent's axes, file units
  std::vector<BvhChannel> channels;                  // in file order (3 or 6)
  int first_channel = 0;                             // index of its first value in a frame
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();  // End Site offset in this joint's axes
};

struct BvhClip {
  std::string source;            // file name (or the label given to ParseBvh), for messages
  std::vector<BvhJoint> joints;  // file order: a parent always precedes its children
  int channel_count = 0;         // values per frame
  int frame_count = 0;
  double frame_time = 0;       // seconds between frames
  std::vector<double> values;  // frame_count x channel_count: file units, rotations in degrees

  int JointIndex(const std::string& name) const;  // -1 when the clip has no such joint
  double Duration() const { return frame_count > 1 ? (frame_count - 1) * frame_time : 0.0; }  // seconds
};

// Parses BVH text. Channels may come in any order and number (3 or 6 per joint); rotations compose
// in the order listed (the first channel is the outermost rotation). Position channels replace the
// offset's component on that axis. Throws InputError naming `source` and the line for a malformed
// file (unexpected or missing keyword, wrong channel count, non-numeric value, truncated motion data).
BvhClip ParseBvh(const std::string& text, const std::string& source);
BvhClip LoadBvh(const std::string& path);  // throws InputError (unreadable or malformed file)

// World placement of one joint: file axes and units.
struct BvhJointPlacement {
  Eigen::Quaterniond world_from_joint = Eigen::Quaterniond::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};
// Forward kinematics at a frame (0 .. frame_count-1), or of the zero pose for frame = -1: every
// rotation identity and every joint at its offset, the skeleton as the hierarchy draws it.
std::vector<BvhJointPlacement> BvhForwardKinematics(const BvhClip& clip, int frame);

}  // namespace hullcap::sim
