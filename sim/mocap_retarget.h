// Real motion capture onto the simulated performer: a BVH clip (sim/bvh_clip.h) is mapped by joint
// name onto the simulator's segments through a joint map (sim/mocap_maps/*.json, docs/formats.md
// "Motion-capture joint map"), each mapped segment takes the source bone's world orientation change
// from the source's reference pose, aligned so its bone points the way the source bone points; the
// root follows the source pelvis, scaled by leg length, centred and put on the floor. See
// docs/simulator.md, "Motion capture".
//
// Two steps: RetargetBvh turns a clip into a RetargetedClip, which knows nothing of the performer's
// proportions; MocapMotion binds it to a Performer and gives a SimPose at any time.
#pragma once

#include "sim/bvh_clip.h"
#include "sim/performer.h"

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hullcap::sim {

// BVH joint name -> simulator segment, read from a map file.
struct MocapMap {
  std::string name;  // "cmu", "cc", "daz", or the map file's "name"
  std::string description;
  std::string up = "auto";  // the clip's up axis: "auto" (detected) or "+X", "-X", "+Y", ... "-Z"
  std::vector<std::pair<std::string, SimSegment>> joints;
  // Where each segment's bone ends in the source, when it is not the joint mapped to the segment's
  // child: "<joint>" (that joint's position), "<joint>:end" (its End Site) or "parent" (the bone
  // points as its parent's does). Empty: the joint mapped to the child segment.
  std::array<std::string, kSimSegmentCount> bone_end;
};
MocapMap ParseMocapMap(const std::string& json_text, const std::string& source);  // throws InputError
MocapMap LoadMocapMap(const std::string& path);                                   // throws InputError
std::vector<std::string> BuiltInMocapMapNames();                                  // {"cmu", "cc", "daz"}
const MocapMap& BuiltInMocapMap(const std::string& name);                         // throws InputError
// Segments every map must map (and every clip must have): hips, thighs, shins, feet, upper arms, forearms.
std::vector<SimSegment> RequiredMocapSegments();
// The built-in map with the largest share of its joint names in the clip, among those whose required
// joints are all present; throws InputError (listing each map's share) when none fits.
const MocapMap& ChooseMocapMap(const BvhClip& clip);
// "auto", a built-in map's name, or a path to a map file (ending in .json).
MocapMap ResolveMocapMap(const BvhClip& clip, const std::string& choice);

enum class MocapFloor {
  kContact,     // the lowest sole point on the floor while the source's feet are down (within 3 % of the
                // leg length of their lowest), lifted by the (scaled) excess in flight (jumps)
  kClipLowest,  // one height offset for the whole clip: the lowest sole point of its lowest frame on the floor
  kPerFrame,    // every frame's lowest sole point on the floor (a planted stance; jumps are lost)
};
const char* MocapFloorName(MocapFloor f);          // "contact", "clip", "frame"
MocapFloor ParseMocapFloor(const std::string& s);  // throws InputError

struct RetargetOptions {
  double start_seconds = 0;      // clip time of the first pose, seconds, >= 0
  double duration_seconds = -1;  // seconds of clip to use; -1 = to its end
  MocapFloor floor = MocapFloor::kContact;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

// A clip retargeted onto the simulator's segments, independent of the performer's proportions.
// "Canonical" axes are the simulator's rest axes: X = the performer's left, Y = back, Z = up.
struct RetargetedClip {
  std::string source;  // the BVH file
  std::string map_name;
  std::string up_axis;            // the clip's up axis, e.g. "+Y"
  bool rest_is_zero_pose = true;  // false: the zero pose is no standing posture, references are clip frames
  RetargetOptions options;
  double frame_time = 0;  // seconds between samples (the clip's)
  double duration = 0;    // seconds used, from options.start_seconds
  int first_frame = 0;    // clip frame of sample 0
  std::array<bool, kSimSegmentCount> mapped{};
  std::array<int, kSimSegmentCount> reference_frame{};  // per mapped segment: -1 = zero pose, else a clip frame
  // Source bone direction at the reference, canonical axes (the foot's projected on the floor).
  std::array<Eigen::Vector3d, kSimSegmentCount> reference_direction;
  // The bone's twist at the reference: the performer's rest axis rest_twist_axis (perpendicular to
  // the bone) turns to reference_twist_axis (canonical axes). From the knee and elbow hinges
  // estimated from the clip where they bend enough (hinge_estimated), else the body's forward (arms)
  // or left (everything else).
  std::array<Eigen::Vector3d, kSimSegmentCount> rest_twist_axis, reference_twist_axis;
  std::array<bool, kSimSegmentCount> hinge_estimated{};
  // Per sample, per mapped segment: world_from_canonical, the source joint's world orientation change
  // from its reference composed with the canonical axes at the reference. The simulator's world: Z up,
  // the performer facing -Y at the start (docs/simulator.md).
  std::vector<std::array<Eigen::Quaterniond, kSimSegmentCount>> world_change;
  // The simulator's world axes from the clip's (rotation only): up to +Z, the body's left at the
  // start (mean over the first second) to +X, so the performer faces -Y.
  Eigen::Quaterniond world_from_source = Eigen::Quaterniond::Identity();
  std::vector<Eigen::Vector3d> pelvis;  // per sample: source hip joints' midpoint, simulator axes, file units
  // Per sample: how high the source's feet are above where they are lowest in the clip (the lowest
  // of their joints and end sites, each against the 5th percentile of its height), file units.
  std::vector<double> foot_clearance;
  double leg_length = 0;  // source hip-to-ankle length, file units

  int SampleCount() const { return int(pelvis.size()); }
  int FrameCount(double fps) const;  // frames of `fps` that fit in `duration`
};

// Throws InputError naming the file for a map that does not fit or a start beyond the clip's end.
RetargetedClip RetargetBvh(const BvhClip& clip, const MocapMap& map, const RetargetOptions& options = {});
// LoadBvh, ResolveMocapMap(map_choice) and RetargetBvh in one: what SimulateOptions::mocap takes.
std::shared_ptr<const RetargetedClip> LoadMocapClip(const std::string& bvh_path, const std::string& map_choice = "auto",
                                                    const RetargetOptions& options = {});

// A retargeted clip bound to one performer: immutable, safe to share between threads.
class MocapMotion {
 public:
  MocapMotion(std::shared_ptr<const RetargetedClip> clip, const Performer& performer);
  // The pose `seconds` after the clip's start time (clamped to the clip): local rotations slerped and
  // the root interpolated between the clip's frames, then put on the floor (options.floor).
  SimPose PoseAt(double seconds) const;
  int FrameCount(double fps) const { return clip_->FrameCount(fps); }
  const RetargetedClip& clip() const { return *clip_; }
  double scale() const { return scale_; }  // performer's leg length / the source's

 private:
  std::shared_ptr<const RetargetedClip> clip_;
  const Performer* performer_;
  double scale_ = 1;
  std::vector<SimPose> samples_;
  std::vector<double> lift_;  // per sample, MocapFloor::kContact: the lowest sole point's height, metres
};

// How far a motion's local rotations leave the joint limits (sim/joint_limits.h), over `frames`
// frames at `fps`: degrees beyond the nearest bound of the worst swing or twist component.
struct JointLimitExcess {
  int rotations = 0;  // segment rotations checked (frames x segments)
  int outside = 0;    // of those, beyond a limit by more than the tolerance
  double tolerance_deg = 1;
  std::array<int, kSimSegmentCount> outside_per_segment{};
  std::array<double, kSimSegmentCount> worst_deg_per_segment{};
  double worst_deg = 0;
  SimSegment worst_segment = SimSegment::kHips;
  std::string Summary() const;  // one line: share outside and the worst segments
};
JointLimitExcess MeasureJointLimits(const MocapMotion& motion, double fps, int frames, double tolerance_deg = 1);

}  // namespace hullcap::sim
