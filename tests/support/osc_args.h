// Reading an OSC handler's arguments in the tests' OSC servers (liblo). liblo hands a handler
// pointers into the received message, which OSC aligns to 4 bytes, typed as lo_arg, a union with
// 64-bit members that asks for 8: reading a member through such a pointer is undefined behaviour
// (UBSan reports it), so the value is copied out of the bytes instead.
#pragma once

#include <lo/lo.h>

#include <cstdint>
#include <cstring>

namespace hullcap::testing {

// OscArg<std::int32_t> for 'i', <float> for 'f', <double> for 'd'.
template <class T>
T OscArg(const lo_arg* a) {
  T v;
  std::memcpy(&v, static_cast<const void*>(a), sizeof v);
  return v;
}

}  // namespace hullcap::testing
