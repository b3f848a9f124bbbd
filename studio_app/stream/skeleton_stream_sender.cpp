#include "studio_app/stream/skeleton_stream_sender.h"

#include "common/input_error.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>

namespace hullcap::stream {

std::string SenderOptions::Check() const {
  if (host.empty()) return "host must name the address the client listens on";
  if (port < 1 || port > 65535) return "port must be between 1 and 65535, not " + std::to_string(port);
  if (!(description_interval_s > 0) || !std::isfinite(description_interval_s))
    return "description_interval_s must be a positive number of seconds";
  return "";
}

void ParseStreamTarget(const std::string& text, SenderOptions* o, const std::string& option) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw InputError(option + " '" + text + "' is not HOST:PORT (e.g. 127.0.0.1:" +
                     std::to_string(kDefaultStreamPort) + ").");
  std::string host = text.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string port = text.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 || std::stoi(port) < 1 ||
      std::stoi(port) > 65535)
    throw InputError(option + " '" + text + "': the port '" + port + "' is not a number between 1 and 65535.");
  o->host = host;
  o->port = std::stoi(port);
}

SkeletonStreamSender::SkeletonStreamSender(const SenderOptions& options, const SkeletonDescription& description)
    : options_(options), target_(options.host + ":" + std::to_string(options.port)) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("stream sender options: " + e + ".");
  EncodeSkeletonDescription(description, 0);  // refuse a bad skeleton before opening anything
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(options.host.c_str(), std::to_string(options.port).c_str(), &hints, &found);
  if (rc != 0 || !found)
    throw InputError("stream: cannot resolve the host " + options.host + " (port " + std::to_string(options.port) +
                     "): " + ::gai_strerror(rc) + ".");
  fd_ = ::socket(found->ai_family, SOCK_DGRAM, 0);
  if (fd_ >= 0) {
    address_.assign(reinterpret_cast<const std::uint8_t*>(found->ai_addr),
                    reinterpret_cast<const std::uint8_t*>(found->ai_addr) + found->ai_addrlen);
  }
  const int err = errno;
  ::freeaddrinfo(found);
  if (fd_ < 0)
    throw InputError("stream: cannot open a UDP socket to send to " + target_ + " (" + std::strerror(err) + ").");
  // Non-blocking: a full send buffer fails at once (EAGAIN) instead of stalling the caller.
  const int flags = ::fcntl(fd_, F_GETFL, 0);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) < 0) {
    const int e = errno;
    ::close(fd_);
    throw InputError("stream: cannot make the socket to " + target_ + " non-blocking (" + std::strerror(e) + ").");
  }
  description_ = description;
}

SkeletonStreamSender::~SkeletonStreamSender() {
  if (fd_ >= 0) ::close(fd_);
}

void SkeletonStreamSender::SendDatagram(const std::vector<std::uint8_t>& bytes, bool description) {
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(address_.data()), socklen_t(address_.size()));
  ++sequence_;  // a dropped datagram leaves a gap in the sequence, as a lost one does
  if (n == ssize_t(bytes.size())) {
    ++(description ? stats_.descriptions : stats_.frames);
    stats_.bytes += bytes.size();
  } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
    ++stats_.dropped;
  } else {
    ++stats_.failed;
    stats_.last_error = "sending to " + target_ + " failed (" + (n < 0 ? std::strerror(errno) : "a partial datagram") + ")";
  }
}

void SkeletonStreamSender::SendDescription() {
  SendDatagram(EncodeSkeletonDescription(description_, sequence_), true);
  description_sent_ = true;
  last_description_ = std::chrono::steady_clock::now();
}

void SkeletonStreamSender::SetDescription(const SkeletonDescription& description) {
  EncodeSkeletonDescription(description, 0);
  description_ = description;
  SendDescription();
}

void SkeletonStreamSender::Send(const SkeletonFrame& frame) {
  const auto now = std::chrono::steady_clock::now();
  if (!description_sent_ || std::chrono::duration<double>(now - last_description_).count() >= options_.description_interval_s)
    SendDescription();
  SendDatagram(EncodeSkeletonFrame(frame, sequence_), false);
}

}  // namespace hullcap::stream
