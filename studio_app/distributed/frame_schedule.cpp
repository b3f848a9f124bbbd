#include "studio_app/distributed/frame_schedule.h"

#include <algorithm>

namespace hullcap::distributed {

ChunkScheduler::ChunkScheduler(int units, int workers, int chunk_frames, int max_chunk_frames)
    : units_(std::max(units, 0)),
      workers_(std::max(workers, 1)),
      chunk_frames_(std::max(chunk_frames, 0)),
      max_chunk_frames_(std::max(max_chunk_frames, 1)) {}

std::pair<int, int> ChunkScheduler::Next() {
  std::lock_guard<std::mutex> lock(mu_);
  const int left = units_ - next_;
  if (left <= 0) return {units_, units_};
  int size = chunk_frames_;
  if (size == 0) size = std::clamp((left + 2 * workers_ - 1) / (2 * workers_), 1, max_chunk_frames_);
  size = std::min(size, left);
  const std::pair<int, int> chunk{next_, next_ + size};
  next_ += size;
  return chunk;
}

int ChunkScheduler::remaining() const {
  std::lock_guard<std::mutex> lock(mu_);
  return units_ - next_;
}

}  // namespace hullcap::distributed
