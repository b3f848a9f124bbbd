// The screen-colour test of chroma keying: is a colour the studio blue? Hue window, saturation and
// value thresholds in HSV (OpenCV's definitions: V = max, S = (max - min) / max, H in degrees).
//
// ChromaTable answers the same question from a 2^18-bit table indexed by the top 6 bits of each
// channel (32 KiB, stays in L1), so the per-pixel kernel never converts to HSV.
#pragma once

#include "capture/keying/keyer_options.h"

#include <array>
#include <cstdint>
#include <vector>

namespace hullcap::keying {

struct Hsv {
  double h_deg = 0;  // 0..360 (0 for greys)
  double s = 0;      // 0..1
  double v = 0;      // 0..1
};
Hsv BgrToHsv(double b, double g, double r);  // channels in 8-bit levels
// Absolute difference of two hues on the circle, degrees (0..180).
double HueDistanceDeg(double a, double b);

// Reference implementation (exact HSV).
bool IsScreenColour(double b, double g, double r, const ChromaKeyOptions& options);

class ChromaTable {
 public:
  static constexpr int kBits = 6;  // per channel
  explicit ChromaTable(const ChromaKeyOptions& options);
  // True when the 6-bit cell of (b, g, r) has the screen's colour at its centre.
  bool IsScreen(std::uint8_t b, std::uint8_t g, std::uint8_t r) const {
    const std::uint32_t i = (std::uint32_t(b >> 2) << 12) | (std::uint32_t(g >> 2) << 6) | std::uint32_t(r >> 2);
    return (bits_[i >> 6] >> (i & 63)) & 1u;
  }
  // Share of all 2^18 cells that are screen-coloured (for reports and tests).
  double ScreenFraction() const;

 private:
  std::vector<std::uint64_t> bits_;
};

}  // namespace hullcap::keying
