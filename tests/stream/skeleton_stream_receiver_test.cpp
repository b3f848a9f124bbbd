// The C++ receiver of the skeleton stream (studio_app/stream/skeleton_stream_receiver.h) over real
// UDP: datagrams that are not valid messages (truncated, oversized up to the largest UDP datagram,
// another version or magic, garbage, counts the bytes cannot hold, invalid values) are dropped and
// counted, and the valid frames sent after each of them still arrive, in order. Sender and receiver
// are on this computer only unless told otherwise.
#include "studio_app/stream/skeleton_stream_receiver.h"
#include "studio_app/stream/skeleton_stream_sender.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <limits>
#include <random>
#include <utility>

namespace hullcap::stream {
namespace {

constexpr std::size_t kLargestUdpDatagram = 65507;  // 65535 less the IPv4 and UDP headers

SkeletonDescription Description() {
  SkeletonDescription d;
  d.skeleton_id = 7;
  d.fps = 30;
  for (int j = 0; j < 4; ++j) {
    StreamJoint J;
    J.name = "Joint" + std::to_string(j);
    J.parent = j - 1;
    J.rest_offset = Eigen::Vector3f(0, 0, 0.1f * j);
    J.bone_length = 0.1f;
    d.joints.push_back(J);
  }
  return d;
}

SkeletonFrame Frame(std::uint32_t frame) {
  SkeletonFrame f;
  f.skeleton_id = 7;
  f.frame = frame;
  f.timestamp_ns = std::int64_t(frame) * 33'333'333;
  for (int j = 0; j < 4; ++j) {
    JointPose p;
    p.position = Eigen::Vector3f(0.01f * frame, 0, 0.1f * j);
    f.joints.push_back(p);
  }
  return f;
}

void PutU16(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v) {
  b[at] = std::uint8_t(v);
  b[at + 1] = std::uint8_t(v >> 8);
}
void PutF32(std::vector<std::uint8_t>& b, std::size_t at, float v) { std::memcpy(&b[at], &v, 4); }

// Every kind of datagram a receiver must refuse, named, built from a valid frame and description.
std::vector<std::pair<std::string, std::vector<std::uint8_t>>> Malformed() {
  const std::vector<std::uint8_t> frame = EncodeSkeletonFrame(Frame(99), 1000);
  const std::vector<std::uint8_t> desc = EncodeSkeletonDescription(Description(), 1000);
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> out;
  out.push_back({"empty", {}});
  for (const std::size_t n : {std::size_t(1), std::size_t(3), std::size_t(4), std::size_t(19), std::size_t(20),
                              std::size_t(35), frame.size() - 1})
    out.push_back({"frame truncated to " + std::to_string(n), {frame.begin(), frame.begin() + long(n)}});
  out.push_back({"description truncated", {desc.begin(), desc.end() - 5}});
  std::vector<std::uint8_t> b = frame;
  b.resize(kLargestUdpDatagram, 0xAB);
  out.push_back({"frame padded to 65507 bytes", b});
  b = desc;
  b.resize(kLargestUdpDatagram, 0);
  out.push_back({"description padded to 65507 bytes", b});
  b = frame;
  PutU16(b, 4, 2);
  out.push_back({"version 2", b});
  b = frame;
  PutU16(b, 4, 0);
  out.push_back({"version 0", b});
  b = frame;
  b[3] = 'J';
  out.push_back({"wrong magic", b});
  b = frame;
  PutU16(b, 6, 3);
  out.push_back({"unknown message type", b});
  b = frame;
  PutU16(b, 16, 0xffff);
  out.push_back({"frame claiming 65535 joints", b});
  b = desc;
  PutU16(b, 16, 0xffff);
  out.push_back({"description claiming 65535 joints", b});
  b = frame;
  b.resize(kLargestUdpDatagram, 0);
  PutU16(b, 16, 0xffff);
  out.push_back({"65507-byte frame claiming 65535 joints", b});
  b = frame;
  PutF32(b, kFrameHeaderBytes, std::numeric_limits<float>::quiet_NaN());
  out.push_back({"NaN position", b});
  b = frame;
  PutF32(b, kFrameHeaderBytes + 12, 2.f);
  out.push_back({"rotation not unit", b});
  b = frame;
  b[kHeaderBytes + 12] = 9;
  out.push_back({"unknown status", b});
  b = desc;
  PutU16(b, kHeaderBytes + 4, 3);  // the root's parent: a later joint
  out.push_back({"root with a parent", b});
  b = desc;
  PutF32(b, kHeaderBytes + 4 + 3 + 6 + 12, 2.f);  // joint 0's rest rotation w (after parent, name, offset)
  out.push_back({"rest rotation not unit", b});
  std::mt19937 rng(11);
  for (const std::size_t n : {std::size_t(100), std::size_t(1400), kLargestUdpDatagram}) {
    std::vector<std::uint8_t> g(n);
    for (auto& c : g) c = std::uint8_t(rng());
    out.push_back({"garbage of " + std::to_string(n) + " bytes", g});
    std::memcpy(g.data(), frame.data(), 8);  // this protocol's magic, version and frame type
    out.push_back({"garbage of " + std::to_string(n) + " bytes after a valid header start", g});
  }
  return out;
}

// A plain UDP socket sending to 127.0.0.1:port.
class RawSender {
 public:
  explicit RawSender(int port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    to_.sin_family = AF_INET;
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to_.sin_port = htons(std::uint16_t(port));
    int big = 1 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDBUF, &big, sizeof big);
  }
  ~RawSender() { ::close(fd_); }
  void Send(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(::sendto(fd_, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_), ssize_t(b.size()))
        << std::strerror(errno);
  }

 private:
  int fd_ = -1;
  sockaddr_in to_{};
};

TEST(StreamReceiver, DropsMalformedDatagramsAndKeepsTheValidFramesAfterThem) {
  ReceiverOptions o;
  o.port = 0;
  SkeletonStreamReceiver receiver(o);
  RawSender sender(receiver.port());
  std::uint32_t sequence = 0;
  sender.Send(EncodeSkeletonDescription(Description(), sequence++));
  std::optional<StreamMessage> m = receiver.Receive(5000);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->header.type, MessageType::kDescription);
  ASSERT_TRUE(receiver.skeleton());
  EXPECT_EQ(receiver.skeleton()->joints.size(), 4u);

  const auto bad = Malformed();
  std::uint32_t frame = 0;
  for (const auto& [what, bytes] : bad) {
    SCOPED_TRACE(what);
    sender.Send(bytes);
    sender.Send(bytes);  // twice: the next datagram of the same kind is dropped as well
    sender.Send(EncodeSkeletonFrame(Frame(++frame), sequence++));
    m = receiver.Receive(5000);
    ASSERT_TRUE(m) << "the valid frame after it never arrived; last error: " << receiver.stats().last_error;
    EXPECT_EQ(m->header.type, MessageType::kFrame);
    EXPECT_EQ(m->frame.frame, frame);
    ASSERT_EQ(m->frame.joints.size(), 4u);
    EXPECT_FLOAT_EQ(m->frame.joints[0].position.x(), 0.01f * frame);
    EXPECT_FALSE(receiver.stats().last_error.empty());
  }
  EXPECT_EQ(receiver.stats().rejected, 2 * bad.size());
  EXPECT_EQ(receiver.stats().frames, bad.size());
  EXPECT_EQ(receiver.stats().descriptions, 1u);
  EXPECT_EQ(receiver.stats().lost, 0u);
  EXPECT_FALSE(receiver.Receive(50));  // nothing else was taken for a message
}

// The sender's default address is this computer, and so is the receiver's: a stream goes to another
// machine only when an address is given.
TEST(StreamReceiver, SenderAndReceiverAreOnThisComputerByDefault) {
  EXPECT_EQ(SenderOptions{}.host, "127.0.0.1");
  EXPECT_EQ(ReceiverOptions{}.host, "127.0.0.1");
  EXPECT_EQ(SenderOptions{}.port, kDefaultStreamPort);

  // A plain socket on 127.0.0.1 sees the default sender's datagrams come from 127.0.0.1.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  SenderOptions so;
  so.port = ntohs(a.sin_port);
  {
    SkeletonStreamSender sender(so, Description());
    sender.Send(Frame(1));
  }
  std::vector<std::uint8_t> b(2048);
  sockaddr_in from{};
  socklen_t from_len = sizeof from;
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  const ssize_t n = ::recvfrom(fd, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
  ::close(fd);
  ASSERT_GT(n, 0);
  EXPECT_EQ(ntohl(from.sin_addr.s_addr), INADDR_LOOPBACK);
  EXPECT_EQ(DecodeMessageHeader(b.data(), std::size_t(n)).type, MessageType::kDescription);

  // The default receiver listens on 127.0.0.1 only.
  ReceiverOptions ro;
  ro.port = 0;
  SkeletonStreamReceiver receiver(ro);
  so.port = receiver.port();
  SkeletonStreamSender sender(so, Description());
  sender.Send(Frame(2));
  const std::optional<StreamMessage> m = receiver.Receive(5000);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->header.type, MessageType::kDescription);
}

TEST(StreamReceiver, OptionsAndBindErrorsAreSentences) {
  ReceiverOptions o;
  o.port = 70000;
  EXPECT_NE(o.Check().find("port"), std::string::npos) << o.Check();
  o = ReceiverOptions{};
  o.host = "";
  EXPECT_NE(o.Check().find("host"), std::string::npos) << o.Check();
  o = ReceiverOptions{};
  o.port = 0;
  SkeletonStreamReceiver first(o);
  o.port = first.port();
  try {
    SkeletonStreamReceiver second(o);
    ADD_FAILURE() << "a second receiver bound the same port";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(o.port)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hullcap::stream
