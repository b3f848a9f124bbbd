// How much slower than the product this build runs, for the tests' own deadlines and real-time
// budgets: HULLCAP_TEST_TIME_SCALE, set by the build for every test when it scales the tests' time
// limits (HULLCAP_TEST_TIMEOUT_SCALE, cmake/HullcapModule.cmake; scripts/sanitize.sh sets both).
// Header only, so that any test can use it without linking the test support library.
#pragma once

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hullcap::testing {

// The factor (1 when unset): a deadline of T seconds at the product's speed is TimeScale() * T here.
inline double TimeScale() {
  const char* text = std::getenv("HULLCAP_TEST_TIME_SCALE");
  if (!text || !*text) return 1;
  char* end = nullptr;
  const double scale = std::strtod(text, &end);
  if (*end != '\0' || !(scale >= 1))
    throw std::invalid_argument("HULLCAP_TEST_TIME_SCALE must be a number of at least 1 (how many times slower "
                                "than the product this build runs), not '" + std::string(text) + "'");
  return scale;
}

// Whether the build runs at the product's speed, so that real-time rates (frames per second, no
// frame dropped) can be asserted; a slower build asserts what its slowdown leaves true.
inline bool RunsAtFullSpeed() { return TimeScale() == 1; }

// A duration stretched by the scale.
template <class Rep, class Period>
std::chrono::steady_clock::duration Scaled(std::chrono::duration<Rep, Period> d) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double, Period>(d) * TimeScale());
}

}  // namespace hullcap::testing
