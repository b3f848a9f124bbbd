// Free disk space, checked before a long write: a command that cannot finish for want of space
// refuses at the start, naming the folder and the figures, instead of filling the disk half-way.
// Estimates are what the output will at least take (docs/reliability.md lists them), so a check
// never refuses a run that would have fitted.
#pragma once

#include <cstdint>
#include <string>

namespace hullcap {

// Bytes free to this process on the file system that holds `path` (the nearest existing ancestor
// when `path` does not exist yet). HULLCAP_FREE_SPACE_BYTES, when set, stands in for the disk (so
// that a full disk can be tried without filling one). known = false when it cannot be read.
struct FreeSpace {
  bool known = false;
  std::uintmax_t available = 0;
};
FreeSpace FreeSpaceAt(const std::string& path);

// Throws InputError when `need_bytes` plus a margin (64 MiB, for everything else that is written
// on the way) is more than is free where `path` lives, e.g. "not enough free disk space for the
// silhouettes of 300 frames in /data/take1: at least 1.2 GB is needed and 0.3 GB is free; free some
// space or write the output elsewhere." An unknown free space is not a refusal.
void RequireFreeSpace(const std::string& path, std::uintmax_t need_bytes, const std::string& what);

std::string FormatBytes(std::uintmax_t bytes);  // "512 kB", "1.2 GB"

// Lower bounds per pixel of the images the studio writes as PNG (measured on simulated and camera
// images: frames 1.5 bytes per pixel, silhouettes 0.014), used by the estimates.
constexpr double kMinPngFrameBytesPerPixel = 1.0;
constexpr double kMinPngMaskBytesPerPixel = 0.01;

}  // namespace hullcap
