// Scheduling priority for the threads that stream and record. Sixteen cameras at 30 fps leave a
// stream thread about 33 ms per frame; on a busy machine a thread that wakes late makes its camera
// skip a frame. Like Aravis's own GigE stream threads, the recorder asks for real-time scheduling
// (SCHED_RR) and falls back to a high nice value, then to normal priority.
#pragma once

#include <string>

namespace hullcap::capture {

enum class StreamPriority {
  kNormal,
  kHigh,      // nice -10
  kRealtime,  // SCHED_RR priority 10 (falls back to kHigh, then kNormal)
};
const char* StreamPriorityName(StreamPriority p);  // "normal", "high", "realtime"
bool ParseStreamPriority(const std::string& name, StreamPriority* out);

// Raises the calling thread's priority for its lifetime and restores it afterwards. Threads
// created meanwhile (Aravis stream threads, the collector, the writer) inherit the raised priority.
class ScopedThreadPriority {
 public:
  explicit ScopedThreadPriority(StreamPriority wanted);
  ~ScopedThreadPriority();
  ScopedThreadPriority(const ScopedThreadPriority&) = delete;
  ScopedThreadPriority& operator=(const ScopedThreadPriority&) = delete;

  StreamPriority obtained() const { return obtained_; }
  // Empty when the wanted priority was obtained, else a sentence saying what was used instead.
  const std::string& note() const { return note_; }

 private:
  StreamPriority obtained_ = StreamPriority::kNormal;
  std::string note_;
  int old_policy_ = 0;
  int old_priority_ = 0;
  int old_nice_ = 0;
  bool restore_policy_ = false;
  bool restore_nice_ = false;
};

}  // namespace hullcap::capture
