#include "capture/thread_priority.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hullcap::capture {

const char* StreamPriorityName(StreamPriority p) {
  switch (p) {
    case StreamPriority::kNormal: return "normal";
    case StreamPriority::kHigh: return "high";
    case StreamPriority::kRealtime: return "realtime";
  }
  return "normal";
}

bool ParseStreamPriority(const std::string& name, StreamPriority* out) {
  for (StreamPriority p : {StreamPriority::kNormal, StreamPriority::kHigh, StreamPriority::kRealtime})
    if (name == StreamPriorityName(p)) {
      *out = p;
      return true;
    }
  return false;
}

namespace {
// On Linux the nice value belongs to the thread (PRIO_PROCESS with the thread id).
int ThreadId() { return int(::syscall(SYS_gettid)); }
}  // namespace

ScopedThreadPriority::ScopedThreadPriority(StreamPriority wanted) {
  if (wanted == StreamPriority::kNormal) return;
  std::string why;
  if (wanted == StreamPriority::kRealtime) {
    sched_param old{};
    if (pthread_getschedparam(pthread_self(), &old_policy_, &old) == 0) {
      old_priority_ = old.sched_priority;
      sched_param sp{};
      sp.sched_priority = 10;
      const int err = pthread_setschedparam(pthread_self(), SCHED_RR, &sp);
      if (err == 0) {
        restore_policy_ = true;
        obtained_ = StreamPriority::kRealtime;
        return;
      }
      why = std::string("real-time scheduling refused (") + std::strerror(err) + ")";
    }
  }
  errno = 0;
  old_nice_ = ::getpriority(PRIO_PROCESS, id_t(ThreadId()));
  if (::setpriority(PRIO_PROCESS, id_t(ThreadId()), -10) == 0) {
    restore_nice_ = true;
    obtained_ = StreamPriority::kHigh;
    if (!why.empty()) note_ = why + "; streaming at nice -10";
    return;
  }
  note_ = (why.empty() ? "" : why + "; ") + "raising the priority was refused (" + std::strerror(errno) +
          "); streaming at normal priority, frames may be skipped on a busy machine";
}

ScopedThreadPriority::~ScopedThreadPriority() {
  if (restore_policy_) {
    sched_param sp{};
    sp.sched_priority = old_priority_;
    pthread_setschedparam(pthread_self(), old_policy_, &sp);
  }
  if (restore_nice_) ::setpriority(PRIO_PROCESS, id_t(ThreadId()), old_nice_);
}

}  // namespace hullcap::capture
