// "hullcap-skeleton-stream/1" (docs/streaming.md): the tracked skeleton as UDP datagrams for
// programs that show or record it as it happens (Blender, Unreal, Unity, MotionBuilder). Two
// messages: the skeleton description (joint names, parents, rest placements; sent at start and
// about once a second so a client joining late learns the hierarchy) and a frame (every joint's
// world position and rotation). Little-endian, float32, world Z up, metres, as hullcap's world.
// The encoder and the decoder are the only code that knows the byte layout.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::stream {

inline constexpr char kStreamMagic[4] = {'H', 'C', 'S', 'K'};
inline constexpr std::uint16_t kStreamProtocolVersion = 1;
inline constexpr const char* kStreamProtocolName = "hullcap-skeleton-stream/1";
// The largest datagram the encoder writes: below a 1500-byte Ethernet MTU less IP and UDP headers,
// so no datagram is ever fragmented.
inline constexpr std::size_t kMaxDatagramBytes = 1400;
inline constexpr std::size_t kHeaderBytes = 20;
inline constexpr std::size_t kFrameHeaderBytes = kHeaderBytes + 16;
inline constexpr std::size_t kFrameJointBytes = 28;  // position xyz, rotation wxyz: 7 float32

enum class MessageType : std::uint16_t { kDescription = 1, kFrame = 2 };
enum class FrameStatus : std::uint8_t { kOk = 0, kPoor = 1, kFailed = 2 };
const char* FrameStatusName(FrameStatus status);  // "ok", "poor", "failed"

// One joint of the streamed rig. Its frame follows Blender's bone convention (the export's
// bone_frames.h): +Y along the bone, +Z towards the performer's front.
struct StreamJoint {
  std::string name;                  // 1..255 bytes of UTF-8
  int parent = -1;                   // index of the parent (< own index); -1 for the root only
  Eigen::Vector3f rest_offset = Eigen::Vector3f::Zero();  // rest position minus the parent's (world axes); root: its rest position
  Eigen::Quaternionf rest_rotation = Eigen::Quaternionf::Identity();  // world rotation of the joint's frame at rest
  float bone_length = 0;             // metres from the joint along its frame's +Y to the bone's end, > 0
};

struct SkeletonDescription {
  std::uint32_t skeleton_id = 0;     // changes whenever the skeleton does; every frame names it
  float fps = 0;                     // nominal frame rate (0 = unknown)
  std::vector<StreamJoint> joints;
  std::string Check() const;         // empty when encodable, else a sentence naming the joint or field
};

struct JointPose {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();                // world metres
  Eigen::Quaternionf rotation = Eigen::Quaternionf::Identity();      // world rotation of the joint's frame, unit
};

struct SkeletonFrame {
  std::uint32_t skeleton_id = 0;
  std::uint32_t frame = 0;           // session frame index
  std::int64_t timestamp_ns = 0;     // capture time of the frame
  FrameStatus status = FrameStatus::kOk;
  std::vector<JointPose> joints;     // one per joint of the description; empty when status is failed
};

// The message header every datagram starts with.
struct MessageHeader {
  MessageType type = MessageType::kFrame;
  std::uint32_t sequence = 0;        // per sender, +1 per datagram (a gap is a lost datagram)
  std::uint32_t skeleton_id = 0;
  std::uint16_t joint_count = 0;
};

// Datagrams. `sequence` is the sender's datagram counter. Throw InputError when the message would
// not be valid (a description that fails Check or exceeds kMaxDatagramBytes, a frame whose joint
// count is wrong for its status, a non-finite value).
std::vector<std::uint8_t> EncodeSkeletonDescription(const SkeletonDescription& description, std::uint32_t sequence);
std::vector<std::uint8_t> EncodeSkeletonFrame(const SkeletonFrame& frame, std::uint32_t sequence);
// Size of a frame datagram with `joints` joints.
std::size_t SkeletonFrameBytes(std::size_t joints);

// Reading: the header of any datagram, then the message of its type. Each throws InputError with a
// sentence for a datagram that is not this protocol, another version, truncated or padded, or holds
// an invalid value (a parent that is not an earlier joint, a rotation that is not a unit quaternion,
// a non-finite number).
MessageHeader DecodeMessageHeader(const std::uint8_t* data, std::size_t size);
SkeletonDescription DecodeSkeletonDescription(const std::uint8_t* data, std::size_t size);
SkeletonFrame DecodeSkeletonFrame(const std::uint8_t* data, std::size_t size);

}  // namespace hullcap::stream
