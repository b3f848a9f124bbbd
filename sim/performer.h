// The simulated performer: an articulated adult body whose skin is one closed, watertight triangle
// mesh skinned to its bones. Ground truth for every stage of the pipeline. An immutable model:
// built from PerformerOptions; a pose (SimPose) is per-frame data.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::sim {

// Segments of the simulated body; each is named after the joint at its proximal end, in the common
// BVH/MotionBuilder convention. parent(s) < s, so forward kinematics is one loop.
enum class SimSegment : int {
  kHips = 0,      // pelvis; origin = pelvis centre (midpoint of the hip joint centres)
  kSpine,         // abdomen; origin = lumbar joint
  kChest,         // chest; origin = thoracic joint
  kNeck,          // neck; origin = base of the neck
  kHead,          // head; origin = head-neck joint; the head centre is a separate landmark
  kLeftShoulder,  // clavicle; origin = sternoclavicular area (fixed in the simulator's motions)
  kLeftArm,       // upper arm; origin = shoulder (glenohumeral) joint centre
  kLeftForeArm,   // forearm; origin = elbow joint centre
  kLeftHand,      // hand; origin = wrist joint centre
  kRightShoulder,
  kRightArm,
  kRightForeArm,
  kRightHand,
  kLeftUpLeg,     // thigh; origin = hip joint centre
  kLeftLeg,       // shin; origin = knee joint centre
  kLeftFoot,      // foot; origin = ankle joint centre
  kRightUpLeg,
  kRightLeg,
  kRightFoot,
  kCount
};
constexpr int kSimSegmentCount = int(SimSegment::kCount);
const char* SegmentName(SimSegment s);  // "Hips", "Spine", ..., "RightFoot"
SimSegment SegmentParent(SimSegment s);  // kHips is its own parent

enum class Clothing {
  kDefault,       // light shirt, mid-grey trousers, skin-coloured hands and face
  kNavyTrousers,  // dark navy trousers: the chroma keyer's hard case
};

struct PerformerOptions {
  double height = 1.75;     // standing height, metres, 1.50 .. 2.00
  double build = 0.4;       // 0 = slim .. 1 = heavy
  std::uint32_t seed = 1;   // seeded random variation of proportions (a few percent)
  Clothing clothing = Clothing::kDefault;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

// A pose: the world placement of the root and each segment's rotation relative to its rest
// orientation in the parent's frame. Rest pose: standing upright, arms hanging, facing +Y... see
// docs/simulator.md for the exact rest pose and facing direction.
struct SimPose {
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // pelvis centre, world metres
  std::array<Eigen::Quaterniond, kSimSegmentCount> local_rotation;  // per segment, parent_from_child
  SimPose();
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;    // world metres
  std::vector<Eigen::Vector3i> triangles;   // counter-clockwise seen from outside (outward normals)
};

// Ground truth of one posed frame.
struct PoseTruth {
  std::array<Eigen::Vector3d, kSimSegmentCount> joint_position;      // segment origins, world metres
  std::array<Eigen::Quaterniond, kSimSegmentCount> segment_rotation;  // world_from_segment
  Eigen::Vector3d head_centre;                                        // world metres
  Eigen::Vector3d head_top;                                           // world metres
  std::array<Eigen::Vector3d, kSimSegmentCount> segment_end;          // distal end of each bone, world
};

class Performer {
 public:
  explicit Performer(const PerformerOptions& options);
  const PerformerOptions& options() const { return options_; }

  // Bone length of each segment (proximal joint to the child joint / end), metres.
  double BoneLength(SimSegment s) const;
  // Pose the skin: one closed, watertight, consistently oriented mesh in world coordinates.
  TriangleMesh PosedMesh(const SimPose& pose) const;
  PoseTruth Truth(const SimPose& pose) const;
  // Per-vertex segment label of the skin (the segment with the largest skinning weight).
  const std::vector<int>& VertexSegment() const;
  // Surface colour (BGR, 0..255) of a skin vertex, from the clothing preset.
  Eigen::Vector3f VertexColour(int vertex) const;

 private:
  struct Impl;
  PerformerOptions options_;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace hullcap::sim
