// Dynamic scheduling of a run's frames: the coordinator hands out chunks of consecutive work units
// on request, so a rank that draws slow frames simply asks less often. With chunk_frames = 0 the
// chunk size is guided: remaining / (2 x workers), at most max_chunk_frames and at least 1, so early
// chunks are large (few messages) and the last ones single frames (little imbalance at the end).
#pragma once

#include <mutex>
#include <utility>

namespace hullcap::distributed {

class ChunkScheduler {
 public:
  // `units` work units [0, units) shared by `workers` workers (>= 1).
  ChunkScheduler(int units, int workers, int chunk_frames = 0, int max_chunk_frames = 32);
  // The next chunk [first, second); empty (first == second) when everything is handed out.
  // Thread-safe.
  std::pair<int, int> Next();
  int remaining() const;

 private:
  mutable std::mutex mu_;
  int next_ = 0;
  int units_;
  int workers_;
  int chunk_frames_;
  int max_chunk_frames_;
};

}  // namespace hullcap::distributed
