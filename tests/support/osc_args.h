// Reading an OSC handler's arguments in the tests' OSC servers (liblo). liblo hands a handler
// pointers into the received message, which OSC aligns to 4 bytes, typed as lo_arg, a union with
// 64-bit members that asks for 8: reading a member through such a pointer is undefined behaviour
// (UBSan reports it), so the value is copied out of the bytes instead.
#pragma once

#include <lo/lo.h>

#include <cstdint>
#include <cstring>

namespace hullcap::testing {

inline std::int32_t OscInt(const lo_arg* a) {
  std::int32_t v;
  std::memcpy(&v, static_cast<const void*>(a), sizeof v);
  return v;
}

inline float OscFloat(const lo_arg* a) {
  float v;
  std::memcpy(&v, static_cast<const void*>(a), sizeof v);
  return v;
}

inline double OscDouble(const lo_arg* a) {
  double v;
  std::memcpy(&v, static_cast<const void*>(a), sizeof v);
  return v;
}

}  // namespace hullcap::testing
