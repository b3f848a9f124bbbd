// ThreadSanitizer cannot see the locking inside Aravis (glib's mutexes are futexes, not pthread
// mutexes), so a buffer that the delivery thread hands back to a stream and the collector pops
// again looks like a race on the buffer's metadata. These mark the hand-off for it: a release
// before a buffer goes back to Aravis, an acquire when it comes out. Nothing in other builds.
#pragma once

#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace hullcap::capture::internal {

inline void HandOffRelease(void* buffer) {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(buffer);
#else
  (void)buffer;
#endif
}
inline void HandOffAcquire(void* buffer) {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(buffer);
#else
  (void)buffer;
#endif
}

}  // namespace hullcap::capture::internal
