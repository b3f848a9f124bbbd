// The flags a silhouette carries in silhouettes/keying.json (docs/formats.md, "Keying"): written by
// the keyer, respected by every stage that reads silhouettes (the carver leaves a camera whose
// silhouette has an unusable flag out of that frame's hull).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

// Bit flags of one keyed frame of one camera. The first group makes a silhouette unusable.
enum SilhouetteFlag : std::uint32_t {
  kFlagMissing = 1u << 0,        // no image (missing, unreadable or truncated file)
  kFlagWrongSize = 1u << 1,      // image size or type differs from the camera's
  kFlagEmpty = 1u << 2,          // (almost) no foreground: nobody in view?
  kFlagAllForeground = 1u << 3,  // most of the view is foreground: lens covered, someone in front?
  kFlagDark = 1u << 4,           // the frame is far darker than the clean plate: lights off, lens cap?
  // Informational:
  kFlagChromaOnly = 1u << 8,     // keyed without a clean plate
  kFlagTouchesBorder = 1u << 9,  // the silhouette reaches the image border (performer cut off)
};
constexpr std::uint32_t kUnusableFlags = kFlagMissing | kFlagWrongSize | kFlagEmpty | kFlagAllForeground | kFlagDark;

// Flag names as written to keying.json ("missing", "wrong_size", ...), in bit order.
std::vector<std::string> FlagNames(std::uint32_t flags);
std::uint32_t ParseFlagName(const std::string& name);  // 0 when unknown

}  // namespace hullcap
