#include "capture/keying/chroma_key.h"

#include <algorithm>
#include <cmath>

namespace hullcap::keying {

Hsv BgrToHsv(double b, double g, double r) {
  const double mx = std::max({b, g, r});
  const double mn = std::min({b, g, r});
  Hsv out;
  out.v = mx / 255.0;
  if (mx <= 0) return out;
  const double d = mx - mn;
  out.s = d / mx;
  if (d <= 0) return out;
  double h;
  if (mx == r)
    h = 60.0 * (g - b) / d;
  else if (mx == g)
    h = 120.0 + 60.0 * (b - r) / d;
  else
    h = 240.0 + 60.0 * (r - g) / d;
  if (h < 0) h += 360.0;
  out.h_deg = h;
  return out;
}

double HueDistanceDeg(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

bool IsScreenColour(double b, double g, double r, const ChromaKeyOptions& o) {
  const Hsv hsv = BgrToHsv(b, g, r);
  return hsv.v >= o.value_min && hsv.s >= o.saturation_min &&
         HueDistanceDeg(hsv.h_deg, o.hue_centre_deg) <= o.hue_half_width_deg;
}

ChromaTable::ChromaTable(const ChromaKeyOptions& options) : bits_((1u << (3 * kBits)) / 64, 0) {
  const int n = 1 << kBits;
  const double step = 256.0 / n;
  for (int b = 0; b < n; ++b)
    for (int g = 0; g < n; ++g)
      for (int r = 0; r < n; ++r) {
        // Cell centre: cell q covers levels [4q, 4q + 3].
        if (!IsScreenColour(b * step + 1.5, g * step + 1.5, r * step + 1.5, options)) continue;
        const std::uint32_t i = (std::uint32_t(b) << 12) | (std::uint32_t(g) << 6) | std::uint32_t(r);
        bits_[i >> 6] |= std::uint64_t(1) << (i & 63);
      }
}

double ChromaTable::ScreenFraction() const {
  std::size_t on = 0;
  for (std::uint64_t w : bits_) on += std::size_t(__builtin_popcountll(w));
  return double(on) / double(bits_.size() * 64);
}

}  // namespace hullcap::keying
