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

// Proportions beyond the seeded few-percent variation: multipliers (1 = the Winter/Dempster mean
// body) applied before the skeleton is rescaled to the standing height, so a longer upper arm is
// longer relative to the body. Real adults span about 0.88 .. 1.12 of each (ANSUR II: upper arm,
// forearm, thigh, shank lengths over stature ~4-5 % SD; biacromial breadth ~5 %, hip breadth ~7 %,
// chest depth ~8 %); Check() allows 0.75 .. 1.30.
struct BodyProportions {
  double upper_arm = 1, forearm = 1, hand = 1;
  double thigh = 1, shank = 1, foot = 1;
  double trunk = 1, neck = 1, head = 1;       // lengths
  double shoulder_width = 1, hip_width = 1;   // joint separations and the torso's breadth with them
  double trunk_depth = 1;                     // front-to-back thickness of the torso
  double limb_girth = 1, torso_girth = 1;     // on top of `build`
  bool IsDefault() const;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

struct PerformerOptions {
  double height = 1.75;     // standing height, metres, 1.50 .. 2.00
  double build = 0.4;       // 0 = slim .. 1 = heavy
  std::uint32_t seed = 1;   // seeded random variation of proportions (a few percent)
  Clothing clothing = Clothing::kDefault;
  // Polygonisation cell of the skin, metres (0.004 .. 0.02); 0 = automatic: 9 mm, coarser for
  // large bodies so the skin stays near 60k triangles.
  double mesh_cell = 0.0;
  BodyProportions proportions;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};
const char* ClothingName(Clothing c);                 // "default", "navy_trousers"
Clothing ParseClothing(const std::string& name);       // throws InputError

// A pose: the world placement of the root and each segment's rotation relative to its rest
// orientation in the parent's frame. Rest pose (all rotations identity): standing upright, legs
// straight down, arms hanging straight down, palms towards the thighs, facing -Y (the performer's
// left is +X, up is +Z); every segment frame is then aligned with the world axes. See
// docs/simulator.md.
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
  // The rest pose with the soles on the floor, pelvis above the world origin.
  SimPose RestPose() const;
  // The pose the skin was polygonised and bound in (an A-pose: arms 40 degrees, legs 7 degrees
  // out, soles flat), pelvis above the world origin.
  SimPose BindPose() const;
  // Lowest point of the soles (world z, metres) in a pose: motions put it on the floor.
  double SoleHeight(const SimPose& pose) const;
  // Skin vertex count and the triangles (shared by every posed mesh).
  const std::vector<Eigen::Vector3i>& Triangles() const;
  int VertexCount() const;
  double MeshCell() const;  // the polygonisation cell used, metres
  // Per-vertex segment label of the skin (the segment with the largest skinning weight).
  const std::vector<int>& VertexSegment() const;
  // Surface colour (BGR, 0..255) of a skin vertex, from the clothing preset.
  Eigen::Vector3f VertexColour(int vertex) const;

 private:
  struct Impl;
  Eigen::Vector3f SkinVertex(const void* transforms, int vertex) const;
  PerformerOptions options_;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace hullcap::sim
