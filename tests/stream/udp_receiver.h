// A UDP socket on 127.0.0.1 at a free port, for the tests that receive the skeleton stream.
#pragma once

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

namespace hullcap::testing {

class UdpReceiver {
 public:
  UdpReceiver() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    int big = 4 << 20;  // room for every datagram of a run: the tests read after the sender is done
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  }
  ~UdpReceiver() { ::close(fd_); }
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;
  int port() const { return port_; }
  // The next datagram, or empty when none comes within timeout_ms.
  std::vector<std::uint8_t> Next(int timeout_ms = 5000) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return {};
    std::vector<std::uint8_t> b(65536);
    const ssize_t n = ::recv(fd_, b.data(), b.size(), 0);
    b.resize(n > 0 ? std::size_t(n) : 0);
    return b;
  }
  // Every datagram already queued, until none comes within idle_ms (the sender has finished).
  std::vector<std::vector<std::uint8_t>> Drain(int idle_ms = 200) {
    std::vector<std::vector<std::uint8_t>> out;
    for (std::vector<std::uint8_t> b = Next(idle_ms); !b.empty(); b = Next(idle_ms)) out.push_back(std::move(b));
    return out;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace hullcap::testing
