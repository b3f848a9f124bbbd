#include "common/heap_reuse.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace hullcap {

void KeepFreedMemoryForReuse() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's upper bound for the threshold on 64-bit
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);  // give memory back to the system only above 1 GB free
#endif
}

}  // namespace hullcap
