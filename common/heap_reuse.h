// The offline stages allocate the same large buffers frame after frame (decoded images, integral
// images, voxel grids of ~9 MB, clean-plate sums). glibc maps each block above its mmap threshold
// afresh and unmaps it on free, so every frame pays the kernel for zeroed pages again (half the time
// of `hullcap carve` on a virtual machine). Raising the threshold to its maximum (32 MB) and keeping
// freed heap memory lets those blocks be reused; the peak memory stays what the stages need.
#pragma once

namespace hullcap {

// Call once at the start of the program (before threads allocate). Harmless where glibc's mallopt
// is not available (does nothing).
void KeepFreedMemoryForReuse();

}  // namespace hullcap
