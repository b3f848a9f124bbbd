// Counter-based random numbers: a value is a pure function of (key, counter), so sensor noise is
// identical whether pixels are computed in order, in parallel or in any tiling.
#pragma once

#include <cstdint>

namespace hullcap::sim {

// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
inline std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
inline std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b) { return Mix64(a ^ Mix64(b + 0x632be59bd9b4e019ULL)); }
inline std::uint64_t Hash64(std::uint64_t key, std::uint64_t counter) { return Mix64(key ^ Mix64(counter)); }

// Standard normal deviates by table look-up: 65536 exact quantiles of N(0, 1), indexed by 16 hash
// bits. Three channels of one pixel use three 16-bit slices of one 64-bit hash.
const float* GaussianTable();  // 65536 entries

}  // namespace hullcap::sim
