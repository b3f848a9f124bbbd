// The tracked skeleton as Open Sound Control (OSC 1.0) over UDP, through liblo, for programs that
// speak OSC rather than hullcap's own stream (TouchDesigner, Max, Pure Data, Processing, Unity and
// Unreal OSC plug-ins). Per frame, bundles sent immediately (timetag "now"):
//   /hullcap/frame          i frame, i status (0 ok, 1 poor, 2 failed), d capture time (seconds)
//   /hullcap/joint/<name>   f x y z (world metres, Z up), f w x y z (the joint frame's world rotation)
// one joint message per joint of the skeleton, none in a failed frame; no bundle is larger than
// kMaxDatagramBytes (the joints then go in several, each led by the frame message).
// docs/streaming.md, "OSC".
// Never throws for network trouble (counted in stats(), as SkeletonStreamSender does).
#pragma once

#include "studio_app/stream/skeleton_stream_format.h"
#include "studio_app/stream/skeleton_stream_sender.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hullcap::stream {

inline constexpr int kDefaultOscPort = 9000;  // the port most OSC tools listen on by default

struct OscSenderStats {
  std::uint64_t frames = 0;     // frames whose every bundle was handed to the network
  std::uint64_t failed = 0;     // frames with a bundle the network refused (last_error says why)
  std::uint64_t datagrams = 0;  // bundles sent
  std::uint64_t bytes = 0;
  std::string last_error;
};

class OscSkeletonSender {
 public:
  // Opens the address (liblo resolves the host when sending); throws InputError for bad options or
  // a skeleton with a joint name that is not a valid OSC address part.
  OscSkeletonSender(const SenderOptions& options, const SkeletonDescription& description);
  ~OscSkeletonSender();
  OscSkeletonSender(const OscSkeletonSender&) = delete;
  OscSkeletonSender& operator=(const OscSkeletonSender&) = delete;

  void SetDescription(const SkeletonDescription& description);
  // Sends the frame as one bundle. Throws InputError only for a frame whose joint count does not
  // match the description (a programming error upstream).
  void Send(const SkeletonFrame& frame);

  // frames sent whole, failed (a bundle refused), bytes, datagrams (bundles), last_error
  const OscSenderStats& stats() const { return stats_; }
  const std::string& target() const { return target_; }

 private:
  struct Address;
  std::unique_ptr<Address> address_;
  std::string target_;
  std::vector<std::string> paths_;  // "/hullcap/joint/<name>" per joint
  OscSenderStats stats_;
};

// "/hullcap/joint/<name>" for a joint name; throws InputError when the name holds a character OSC
// addresses reserve (space # * , / ? [ ] { } or a control character).
std::string OscJointPath(const std::string& joint_name);

}  // namespace hullcap::stream
