#include "live/session_player.h"

#include "capture/keying/key_session.h"
#include "common/input_error.h"
#include "session/session.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <thread>

namespace hullcap::live {

std::vector<Frameset> PreloadFramesets(const Session& session, int count) {
  if (count < 1) throw InputError("live: at least one frame must be read into memory (got " + std::to_string(count) + ").");
  const int first = session.first_frame();
  const int n = std::min(count, session.end_frame() - first);
  if (n <= 0) throw InputError("live: the session " + session.dir() + " has no frames to play.");
  std::vector<Frameset> frames(static_cast<std::size_t>(n));
  const std::size_t cameras = session.rig().cameras.size();
  for (std::size_t f = 0; f < frames.size(); ++f) {
    frames[f].frame = first + int(f);
    frames[f].cameras.resize(cameras);
  }
  tbb::parallel_for(std::size_t(0), std::size_t(n) * cameras, [&](std::size_t k) {
    const std::size_t f = k / cameras, c = k % cameras;
    frames[f].cameras[c] = keying::ReadCameraImage(session, int(c), frames[f].frame);
  });
  return frames;
}

void PlayFramesets(const std::vector<Frameset>& frames, double fps, double duration, LivePipeline& pipeline,
                   const std::function<void()>& tick, const std::atomic<bool>* stop) {
  if (frames.empty()) throw InputError("live: no framesets to play.");
  if (!(fps > 0)) throw InputError("live: the playback frame rate must be positive.");
  const auto ticks = [](double seconds) {
    return std::chrono::duration_cast<LiveClock::duration>(std::chrono::duration<double>(seconds));
  };
  const auto start = LiveClock::now();
  for (long long k = 0;; ++k) {
    const auto due = start + ticks(double(k) / fps);
    if (due - start >= ticks(duration)) break;
    std::this_thread::sleep_until(due);
    if (stop && stop->load()) break;
    pipeline.Push(frames[std::size_t(k % (long long)frames.size())], LiveClock::now());
    if (tick) tick();
  }
}

}  // namespace hullcap::live
