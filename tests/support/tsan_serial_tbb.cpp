// Linked into the test programs of a ThreadSanitizer build only (hullcap_tsan_test_program in
// cmake/HullcapModule.cmake): oneTBB runs every parallel loop on the thread that calls it.
//
// Debian's libtbb is not instrumented, so ThreadSanitizer cannot see a loop's workers join the
// thread that started the loop, and reports what they hand back (the loop's results, the loop's
// own state on the caller's stack) as races. A suppression can only match such a report while the
// sanitizer still holds the worker's history, which the next long loop overwrites ("failed to
// restore the stack"), so the reports escaped it at random. On the calling thread a loop has no
// join to miss, and the threads hullcap starts itself (the cameras' collector and delivery, the
// recorder, the live pipeline's stages) still run at the same time as in the product. The frame
// runner's test keeps its loops parallel (TSAN_PARALLEL_LOOPS): its concurrent frames are oneTBB's.
#include <tbb/global_control.h>

namespace {

// Never destroyed: it must outlive every loop, including those of static destructors.
const tbb::global_control* const kSerialLoops =
    new tbb::global_control(tbb::global_control::max_allowed_parallelism, 1);

}  // namespace
