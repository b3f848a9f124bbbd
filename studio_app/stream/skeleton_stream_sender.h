// Sends "hullcap-skeleton-stream/1" datagrams (skeleton_stream_format.h) to one UDP address. Never
// blocks its caller: the socket is non-blocking, and a datagram the socket buffer has no room for
// is dropped and counted (a live client wants the newest pose, not a queue of old ones). The
// skeleton description goes out before the first frame and again every description_interval_s.
#pragma once

#include "studio_app/stream/skeleton_stream_format.h"

#include <chrono>
#include <cstdint>
#include <string>

namespace hullcap::stream {

inline constexpr int kDefaultStreamPort = 14747;

struct SenderOptions {
  std::string host = "127.0.0.1";   // where the client listens: an address or a host name
  int port = kDefaultStreamPort;    // 1..65535
  double description_interval_s = 1.0;  // > 0: how often the description is repeated
  std::string Check() const;        // empty when valid, else a sentence naming the field
};

// "HOST:PORT" (an IPv6 address in brackets: "[::1]:14747") into options.host and options.port;
// throws InputError with a sentence naming the option and the text.
void ParseStreamTarget(const std::string& text, SenderOptions* options, const std::string& option = "--stream-to");

struct SenderStats {
  std::uint64_t frames = 0;        // frame datagrams handed to the network
  std::uint64_t descriptions = 0;  // description datagrams handed to the network
  std::uint64_t bytes = 0;         // of both
  std::uint64_t dropped = 0;       // datagrams dropped: the socket buffer was full
  std::uint64_t failed = 0;        // datagrams the network refused otherwise (last_error says why)
  std::string last_error;
};

class SkeletonStreamSender {
 public:
  // Resolves the host and opens the socket; throws InputError naming host and port.
  SkeletonStreamSender(const SenderOptions& options, const SkeletonDescription& description);
  ~SkeletonStreamSender();
  SkeletonStreamSender(const SkeletonStreamSender&) = delete;
  SkeletonStreamSender& operator=(const SkeletonStreamSender&) = delete;

  // A new skeleton (another template): sent at once, and repeated from now on.
  void SetDescription(const SkeletonDescription& description);
  // Sends the frame (and the description first when it is due). Throws InputError only for a frame
  // that cannot be encoded (skeleton_stream_format.h); network trouble is counted in stats().
  void Send(const SkeletonFrame& frame);

  const SenderStats& stats() const { return stats_; }
  const std::string& target() const { return target_; }  // "host:port"

 private:
  void SendDatagram(const std::vector<std::uint8_t>& bytes, bool description);
  void SendDescription();

  SenderOptions options_;
  std::string target_;
  int fd_ = -1;
  std::vector<std::uint8_t> address_;  // the resolved sockaddr
  SkeletonDescription description_;
  std::uint32_t sequence_ = 0;
  bool description_sent_ = false;
  std::chrono::steady_clock::time_point last_description_;
  SenderStats stats_;
};

}  // namespace hullcap::stream
