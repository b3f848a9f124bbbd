// Limits the TBB (and OpenCV, which runs on TBB here) threads of this process for a scope: several
// ranks on one node each get their share of the cores instead of all oversubscribing them.
#pragma once

#include <memory>

namespace hullcap::distributed {

class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);  // <= 0: no limit
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;
  int threads() const { return threads_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int threads_;
};

// Threads per process when `ranks_on_node` ranks share this node's cores (at least 1).
int ThreadsPerRank(int ranks_on_node);

}  // namespace hullcap::distributed
