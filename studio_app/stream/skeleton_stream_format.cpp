#include "studio_app/stream/skeleton_stream_format.h"

#include "common/input_error.h"

#include <cmath>
#include <cstring>

namespace hullcap::stream {
namespace {

// Little-endian writing and reading, independent of the host's byte order.
class Writer {
 public:
  void U8(std::uint8_t v) { bytes.push_back(v); }
  void U16(std::uint16_t v) { for (int i = 0; i < 2; ++i) U8(std::uint8_t(v >> (8 * i))); }
  void U32(std::uint32_t v) { for (int i = 0; i < 4; ++i) U8(std::uint8_t(v >> (8 * i))); }
  void I64(std::int64_t v) { for (int i = 0; i < 8; ++i) U8(std::uint8_t(std::uint64_t(v) >> (8 * i))); }
  void F32(float v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    U32(u);
  }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, const char* what) : data_(data), size_(size), what_(what) {}
  void Need(std::size_t n) const {
    if (size_ - pos_ < n)
      throw InputError(std::string("skeleton stream: the ") + what_ + " datagram is truncated (" +
                       std::to_string(size_) + " bytes, more needed at byte " + std::to_string(pos_) + ").");
  }
  std::uint8_t U8() { Need(1); return data_[pos_++]; }
  std::uint16_t U16() { Need(2); std::uint16_t v = std::uint16_t(data_[pos_] | (data_[pos_ + 1] << 8)); pos_ += 2; return v; }
  std::uint32_t U32() {
    Need(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(data_[pos_ + i]) << (8 * i);
    pos_ += 4;
    return v;
  }
  std::int64_t I64() {
    Need(8);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= std::uint64_t(data_[pos_ + i]) << (8 * i);
    pos_ += 8;
    return std::int64_t(v);
  }
  float F32(const char* field) {
    const std::uint32_t u = U32();
    float v;
    std::memcpy(&v, &u, 4);
    if (!std::isfinite(v))
      throw InputError(std::string("skeleton stream: the ") + what_ + " datagram holds a non-finite " + field + ".");
    return v;
  }
  std::string Bytes(std::size_t n) { Need(n); std::string s(reinterpret_cast<const char*>(data_ + pos_), n); pos_ += n; return s; }
  std::size_t pos() const { return pos_; }
  std::size_t size() const { return size_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
  const char* what_;
};

void WriteHeader(Writer& w, MessageType type, std::uint32_t sequence, std::uint32_t skeleton_id, std::size_t joints) {
  for (char c : kStreamMagic) w.U8(std::uint8_t(c));
  w.U16(kStreamProtocolVersion);
  w.U16(std::uint16_t(type));
  w.U32(sequence);
  w.U32(skeleton_id);
  w.U16(std::uint16_t(joints));
  w.U16(0);  // reserved
}

bool Finite(const Eigen::Vector3f& v) { return v.allFinite(); }
bool Unit(const Eigen::Quaternionf& q) { return q.coeffs().allFinite() && std::abs(q.norm() - 1.0f) < 1e-3f; }

void WriteQuaternion(Writer& w, const Eigen::Quaternionf& q) {
  w.F32(q.w()); w.F32(q.x()); w.F32(q.y()); w.F32(q.z());
}
Eigen::Quaternionf ReadQuaternion(Reader& r, const char* what, const std::string& joint) {
  const float qw = r.F32("rotation"), qx = r.F32("rotation"), qy = r.F32("rotation"), qz = r.F32("rotation");
  const Eigen::Quaternionf q(qw, qx, qy, qz);
  if (!Unit(q))
    throw InputError(std::string("skeleton stream: the ") + what + " datagram's rotation of " + joint +
                     " is not a unit quaternion (norm " + std::to_string(q.norm()) + ").");
  return q;
}
Eigen::Vector3f ReadVector(Reader& r, const char* field) {
  const float x = r.F32(field), y = r.F32(field), z = r.F32(field);
  return {x, y, z};
}

void ExpectType(const MessageHeader& h, MessageType type, const char* what) {
  if (h.type != type)
    throw InputError(std::string("skeleton stream: the datagram is a message of type ") + std::to_string(int(h.type)) +
                     ", not a " + what + ".");
}

MessageHeader ReadHeader(Reader& r) {
  if (r.size() < 4 || std::memcmp(r.Bytes(4).data(), kStreamMagic, 4) != 0)
    throw InputError(std::string("skeleton stream: the datagram does not start with the magic 'HCSK' of ") +
                     kStreamProtocolName + " (" + std::to_string(r.size()) + " bytes).");
  const std::uint16_t version = r.U16();
  if (version != kStreamProtocolVersion)
    throw InputError("skeleton stream: the datagram is protocol version " + std::to_string(version) +
                     "; this reader knows version " + std::to_string(kStreamProtocolVersion) + " only.");
  MessageHeader h;
  const std::uint16_t type = r.U16();
  if (type != std::uint16_t(MessageType::kDescription) && type != std::uint16_t(MessageType::kFrame))
    throw InputError("skeleton stream: the datagram's message type " + std::to_string(type) +
                     " is unknown (1 = skeleton description, 2 = frame).");
  h.type = MessageType(type);
  h.sequence = r.U32();
  h.skeleton_id = r.U32();
  h.joint_count = r.U16();
  r.U16();  // reserved
  return h;
}

void ExpectEnd(const Reader& r, const char* what) {
  if (r.pos() != r.size())
    throw InputError(std::string("skeleton stream: the ") + what + " datagram has " + std::to_string(r.size() - r.pos()) +
                     " bytes after its last joint.");
}

}  // namespace

const char* FrameStatusName(FrameStatus s) {
  switch (s) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kPoor: return "poor";
    case FrameStatus::kFailed: return "failed";
  }
  return "unknown";
}

std::string SkeletonDescription::Check() const {
  if (joints.empty()) return "the skeleton has no joints";
  if (joints.size() > 0xffff) return "the skeleton has more than 65535 joints";
  if (!std::isfinite(fps) || fps < 0) return "fps must be zero (unknown) or a positive frame rate";
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const StreamJoint& J = joints[j];
    const std::string who = "joint " + std::to_string(j) + " (" + J.name + ")";
    if (J.name.empty() || J.name.size() > 255) return "joint " + std::to_string(j) + ": the name must be 1 to 255 bytes";
    if (j == 0 && J.parent != -1) return who + ": the root has no parent";
    if (j > 0 && (J.parent < 0 || J.parent >= int(j))) return who + ": the parent must be an earlier joint";
    if (!Finite(J.rest_offset)) return who + ": the rest offset is not finite";
    if (!Unit(J.rest_rotation)) return who + ": the rest rotation is not a unit quaternion";
    if (!(J.bone_length > 0) || !std::isfinite(J.bone_length)) return who + ": the bone length must be positive";
  }
  return "";
}

std::vector<std::uint8_t> EncodeSkeletonDescription(const SkeletonDescription& d, std::uint32_t sequence) {
  if (const std::string e = d.Check(); !e.empty()) throw InputError("skeleton stream description: " + e + ".");
  Writer w;
  WriteHeader(w, MessageType::kDescription, sequence, d.skeleton_id, d.joints.size());
  w.F32(d.fps);
  for (const StreamJoint& j : d.joints) {
    w.U16(std::uint16_t(std::int16_t(j.parent)));
    w.U8(std::uint8_t(j.name.size()));
    for (char c : j.name) w.U8(std::uint8_t(c));
    for (int k = 0; k < 3; ++k) w.F32(j.rest_offset[k]);
    WriteQuaternion(w, j.rest_rotation);
    w.F32(j.bone_length);
  }
  if (w.bytes.size() > kMaxDatagramBytes)
    throw InputError("skeleton stream description: " + std::to_string(d.joints.size()) + " joints take " +
                     std::to_string(w.bytes.size()) + " bytes, more than a datagram's " +
                     std::to_string(kMaxDatagramBytes) + " (shorter joint names would fit).");
  return w.bytes;
}

std::size_t SkeletonFrameBytes(std::size_t joints) { return kFrameHeaderBytes + kFrameJointBytes * joints; }

std::vector<std::uint8_t> EncodeSkeletonFrame(const SkeletonFrame& f, std::uint32_t sequence) {
  const std::string where = "skeleton stream frame " + std::to_string(f.frame) + ": ";
  if (f.status == FrameStatus::kFailed && !f.joints.empty())
    throw InputError(where + "a failed frame carries no joints.");
  if (f.status != FrameStatus::kFailed && f.joints.empty()) throw InputError(where + "an ok or poor frame needs its joints.");
  if (SkeletonFrameBytes(f.joints.size()) > kMaxDatagramBytes)
    throw InputError(where + std::to_string(f.joints.size()) + " joints take more than a datagram's " +
                     std::to_string(kMaxDatagramBytes) + " bytes.");
  Writer w;
  w.bytes.reserve(SkeletonFrameBytes(f.joints.size()));
  WriteHeader(w, MessageType::kFrame, sequence, f.skeleton_id, f.joints.size());
  w.U32(f.frame);
  w.I64(f.timestamp_ns);
  w.U8(std::uint8_t(f.status));
  for (int k = 0; k < 3; ++k) w.U8(0);  // reserved
  for (std::size_t j = 0; j < f.joints.size(); ++j) {
    const JointPose& p = f.joints[j];
    if (!Finite(p.position) || !Unit(p.rotation))
      throw InputError(where + "joint " + std::to_string(j) + " has a non-finite position or a rotation that is not a unit quaternion.");
    for (int k = 0; k < 3; ++k) w.F32(p.position[k]);
    WriteQuaternion(w, p.rotation);
  }
  return w.bytes;
}

MessageHeader DecodeMessageHeader(const std::uint8_t* data, std::size_t size) {
  Reader r(data, size, "message");
  return ReadHeader(r);
}

SkeletonDescription DecodeSkeletonDescription(const std::uint8_t* data, std::size_t size) {
  Reader r(data, size, "skeleton description");
  const MessageHeader h = ReadHeader(r);
  ExpectType(h, MessageType::kDescription, "skeleton description");
  if (h.joint_count == 0) throw InputError("skeleton stream: the skeleton description has no joints.");
  SkeletonDescription d;
  d.skeleton_id = h.skeleton_id;
  d.fps = r.F32("fps");
  for (int j = 0; j < h.joint_count; ++j) {
    StreamJoint J;
    J.parent = std::int16_t(r.U16());
    J.name = r.Bytes(r.U8());
    J.rest_offset = ReadVector(r, "rest offset");
    J.rest_rotation = ReadQuaternion(r, "skeleton description", J.name);
    J.bone_length = r.F32("bone length");
    d.joints.push_back(J);
  }
  ExpectEnd(r, "skeleton description");
  if (const std::string e = d.Check(); !e.empty()) throw InputError("skeleton stream: the skeleton description's " + e + ".");
  return d;
}

SkeletonFrame DecodeSkeletonFrame(const std::uint8_t* data, std::size_t size) {
  Reader r(data, size, "frame");
  const MessageHeader h = ReadHeader(r);
  ExpectType(h, MessageType::kFrame, "frame");
  SkeletonFrame f;
  f.skeleton_id = h.skeleton_id;
  f.frame = r.U32();
  f.timestamp_ns = r.I64();
  const std::uint8_t status = r.U8();
  if (status > std::uint8_t(FrameStatus::kFailed))
    throw InputError("skeleton stream: frame " + std::to_string(f.frame) + " has the unknown status " +
                     std::to_string(status) + " (0 = ok, 1 = poor, 2 = failed).");
  f.status = FrameStatus(status);
  r.Bytes(3);  // reserved
  if ((f.status == FrameStatus::kFailed) != (h.joint_count == 0))
    throw InputError("skeleton stream: frame " + std::to_string(f.frame) + " is " + FrameStatusName(f.status) +
                     " with " + std::to_string(h.joint_count) + " joints (a failed frame carries none, any other some).");
  r.Need(kFrameJointBytes * h.joint_count);
  f.joints.resize(h.joint_count);
  for (int j = 0; j < h.joint_count; ++j) {
    f.joints[j].position = ReadVector(r, "position");
    f.joints[j].rotation = ReadQuaternion(r, "frame", "joint " + std::to_string(j));
  }
  ExpectEnd(r, "frame");
  return f;
}

}  // namespace hullcap::stream
