// Receives "hullcap-skeleton-stream/1" datagrams (skeleton_stream_format.h) on a UDP address: the C++
// counterpart of the Python reference client (python/hullcap/stream.py). Whatever arrives that is not
// a valid message of the protocol (truncated, padded or oversized, another version, not this
// protocol at all, a count its bytes cannot hold, an invalid value) is dropped and counted, and the
// receiver goes on with the next datagram: a stream is read from an open port anyone can send to.
#pragma once

#include "studio_app/stream/skeleton_stream_format.h"
#include "studio_app/stream/skeleton_stream_sender.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hullcap::stream {

struct ReceiverOptions {
  std::string host = "127.0.0.1";  // the address to listen on: this computer only unless told otherwise
  int port = kDefaultStreamPort;   // 0..65535; 0 = any free port (port() tells which)
  std::string Check() const;       // empty when valid, else a sentence naming the field
};

struct ReceiverStats {
  std::uint64_t descriptions = 0;  // valid skeleton descriptions received
  std::uint64_t frames = 0;        // valid frames received
  std::uint64_t rejected = 0;      // datagrams dropped: not a valid message (last_error says why)
  std::uint64_t lost = 0;          // gaps in the sender's sequence numbers (datagrams the network lost)
  std::string last_error;
};

// One valid message: a description or a frame (by header.type).
struct StreamMessage {
  MessageHeader header;
  SkeletonDescription description;  // when header.type is kDescription
  SkeletonFrame frame;              // when header.type is kFrame
};

class SkeletonStreamReceiver {
 public:
  // Resolves the host and binds the socket; throws InputError naming host and port.
  explicit SkeletonStreamReceiver(const ReceiverOptions& options);
  ~SkeletonStreamReceiver();
  SkeletonStreamReceiver(const SkeletonStreamReceiver&) = delete;
  SkeletonStreamReceiver& operator=(const SkeletonStreamReceiver&) = delete;

  // The next valid message, or nothing when none arrives within timeout_ms (< 0: wait for one).
  // Invalid datagrams on the way are dropped and counted in stats().
  std::optional<StreamMessage> Receive(int timeout_ms);
  // The last skeleton description received, if any.
  const std::optional<SkeletonDescription>& skeleton() const { return skeleton_; }
  const ReceiverStats& stats() const { return stats_; }
  int port() const { return port_; }  // the port bound

 private:
  int fd_ = -1;
  int port_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::optional<SkeletonDescription> skeleton_;
  std::optional<std::uint32_t> last_sequence_;
  ReceiverStats stats_;
};

}  // namespace hullcap::stream
