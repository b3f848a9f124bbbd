#include "studio_app/stream/osc_skeleton_sender.h"

#include "common/input_error.h"

#include <lo/lo.h>

namespace hullcap::stream {

struct OscSkeletonSender::Address {
  lo_address a = nullptr;
  ~Address() {
    if (a) lo_address_free(a);
  }
};

std::string OscJointPath(const std::string& name) {
  if (name.empty()) throw InputError("OSC: a joint has an empty name.");
  for (unsigned char c : name)
    if (c < 0x21 || c == 0x7f || std::string(" #*,/?[]{}").find(char(c)) != std::string::npos)
      throw InputError("OSC: the joint name '" + name + "' holds a character OSC addresses reserve ('" +
                       std::string(1, char(c)) + "'); choose other joint names (--names).");
  return "/hullcap/joint/" + name;
}

OscSkeletonSender::OscSkeletonSender(const SenderOptions& options, const SkeletonDescription& description)
    : address_(std::make_unique<Address>()), target_(options.host + ":" + std::to_string(options.port)) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("OSC sender options: " + e + ".");
  SetDescription(description);
  address_->a = lo_address_new(options.host.c_str(), std::to_string(options.port).c_str());
  if (!address_->a) throw InputError("OSC: cannot open an address for " + target_ + ".");
}

OscSkeletonSender::~OscSkeletonSender() = default;

void OscSkeletonSender::SetDescription(const SkeletonDescription& description) {
  std::vector<std::string> paths;
  for (const StreamJoint& j : description.joints) paths.push_back(OscJointPath(j.name));
  paths_ = std::move(paths);
}

void OscSkeletonSender::Send(const SkeletonFrame& frame) {
  const bool failed = frame.status == FrameStatus::kFailed;
  if (!failed && frame.joints.size() != paths_.size())
    throw InputError("OSC: a frame of " + std::to_string(frame.joints.size()) + " joints for a skeleton of " +
                     std::to_string(paths_.size()));
  auto head = [&] {
    lo_message m = lo_message_new();
    lo_message_add_int32(m, std::int32_t(frame.frame));
    lo_message_add_int32(m, std::int32_t(frame.status));
    lo_message_add_double(m, double(frame.timestamp_ns) * 1e-9);
    return m;
  };
  // Bundles of at most kMaxDatagramBytes, as the stream's own datagrams, so that none is fragmented
  // on an Ethernet link: the joints split over as many as needed, each led by the frame message.
  std::vector<lo_bundle> bundles;
  std::size_t size = 0;
  auto open_bundle = [&] {
    bundles.push_back(lo_bundle_new(LO_TT_IMMEDIATE));
    lo_message h = head();
    size = 16 + 4 + lo_message_length(h, "/hullcap/frame");  // "#bundle", the time tag, the first element
    lo_bundle_add_message(bundles.back(), "/hullcap/frame", h);
  };
  open_bundle();
  if (!failed) {
    for (std::size_t i = 0; i < paths_.size(); ++i) {
      const JointPose& p = frame.joints[i];
      lo_message m = lo_message_new();
      for (int k = 0; k < 3; ++k) lo_message_add_float(m, p.position[k]);
      lo_message_add_float(m, p.rotation.w());
      lo_message_add_float(m, p.rotation.x());
      lo_message_add_float(m, p.rotation.y());
      lo_message_add_float(m, p.rotation.z());
      const std::size_t add = 4 + lo_message_length(m, paths_[i].c_str());
      if (size + add > kMaxDatagramBytes) open_bundle();
      lo_bundle_add_message(bundles.back(), paths_[i].c_str(), m);
      size += add;
    }
  }
  bool ok = true;
  for (lo_bundle b : bundles) {
    const std::size_t bytes = lo_bundle_length(b);
    if (lo_send_bundle(address_->a, b) >= 0) {
      stats_.bytes += bytes;
      ++stats_.datagrams;
    } else {
      ok = false;
      const char* why = lo_address_errstr(address_->a);
      stats_.last_error = why ? why : "the network refused the bundle";
    }
    lo_bundle_free_recursive(b);
  }
  ++(ok ? stats_.frames : stats_.failed);
}

}  // namespace hullcap::stream
