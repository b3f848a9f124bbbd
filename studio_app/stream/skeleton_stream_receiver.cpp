#include "studio_app/stream/skeleton_stream_receiver.h"

#include "common/input_error.h"

#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace hullcap::stream {

namespace {
// A UDP datagram holds at most 65535 bytes less its headers; one byte more tells a longer one apart.
constexpr std::size_t kBufferBytes = 65536 + 1;
}  // namespace

std::string ReceiverOptions::Check() const {
  if (host.empty()) return "host must name the address to listen on (127.0.0.1: this computer only)";
  if (port < 0 || port > 65535) return "port must be between 0 (any free port) and 65535, not " + std::to_string(port);
  return "";
}

SkeletonStreamReceiver::SkeletonStreamReceiver(const ReceiverOptions& options) : buffer_(kBufferBytes) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("stream receiver options: " + e + ".");
  const std::string where = options.host + ":" + std::to_string(options.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(options.host.c_str(), std::to_string(options.port).c_str(), &hints, &found);
  if (rc != 0 || !found)
    throw InputError("stream: cannot resolve the address " + options.host + " to listen on: " + ::gai_strerror(rc) + ".");
  fd_ = ::socket(found->ai_family, SOCK_DGRAM, 0);
  int err = errno;
  if (fd_ >= 0) {
    int room = 1 << 20;  // a burst of large datagrams (valid or not) is not dropped before it is read
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &room, sizeof room);
  }
  if (fd_ >= 0 && ::bind(fd_, found->ai_addr, found->ai_addrlen) != 0) {
    err = errno;
    ::close(fd_);
    fd_ = -1;
  }
  ::freeaddrinfo(found);
  if (fd_ < 0)
    throw InputError("stream: cannot listen on " + where + " (" + std::strerror(err) +
                     "); is another program listening there?");
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = a.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port)
                                  : ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
}

SkeletonStreamReceiver::~SkeletonStreamReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<StreamMessage> SkeletonStreamReceiver::Receive(int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms < 0 ? 0 : timeout_ms);
  for (;;) {
    int wait = -1;
    if (timeout_ms >= 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      wait = left > 0 ? int(left) : 0;
    }
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, wait);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) return std::nullopt;
    // MSG_TRUNC: the datagram's real length even when it is longer than the buffer.
    const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size(), MSG_TRUNC);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
      stats_.last_error = std::string("receive failed: ") + std::strerror(errno);
      return std::nullopt;
    }
    const std::size_t size = std::size_t(n);
    StreamMessage m;
    try {
      if (size > buffer_.size())
        throw InputError("skeleton stream: a datagram of " + std::to_string(size) + " bytes is larger than any message.");
      m.header = DecodeMessageHeader(buffer_.data(), size);
      if (m.header.type == MessageType::kDescription)
        m.description = DecodeSkeletonDescription(buffer_.data(), size);
      else
        m.frame = DecodeSkeletonFrame(buffer_.data(), size);
    } catch (const InputError& e) {
      ++stats_.rejected;
      stats_.last_error = e.what();
      continue;
    }
    if (last_sequence_ && m.header.sequence > *last_sequence_ + 1ull)
      stats_.lost += m.header.sequence - *last_sequence_ - 1;
    last_sequence_ = m.header.sequence;
    if (m.header.type == MessageType::kDescription) {
      ++stats_.descriptions;
      skeleton_ = m.description;
    } else {
      ++stats_.frames;
    }
    return m;
  }
}

}  // namespace hullcap::stream
