// Integers read from JSON that outside programs may have written: nlohmann's get<int>() casts any
// number, and a cast of 8e12 to int (or of 2.5 to a count) is undefined or wrong. These check that
// the value is an integer the type holds and throw InputError naming `what` otherwise.
#pragma once

#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>

namespace hullcap {

template <typename T>
T JsonInteger(const nlohmann::json& v, const std::string& what) {
  static_assert(std::numeric_limits<T>::is_integer, "JsonInteger reads integer types");
  const std::string range = " must be an integer from " + std::to_string(std::numeric_limits<T>::min()) + " to " +
                            std::to_string(std::numeric_limits<T>::max());
  if (v.is_number_unsigned()) {
    const auto u = v.get<unsigned long long>();
    if (u > static_cast<unsigned long long>(std::numeric_limits<T>::max())) throw InputError(what + range);
    return static_cast<T>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<long long>();
    if ((std::numeric_limits<T>::is_signed && i < static_cast<long long>(std::numeric_limits<T>::min())) ||
        (!std::numeric_limits<T>::is_signed && i < 0) ||
        (i > 0 && static_cast<unsigned long long>(i) > static_cast<unsigned long long>(std::numeric_limits<T>::max())))
      throw InputError(what + range);
    return static_cast<T>(i);
  }
  if (v.is_number_float()) {
    // Bounds as doubles: 2^63 is exact, so "< max + 1" is the test that cannot round past the type.
    const double d = v.get<double>();
    const double lo = static_cast<double>(std::numeric_limits<T>::min());
    const double hi = std::ldexp(1.0, std::numeric_limits<T>::digits);
    if (!std::isfinite(d) || d != std::floor(d) || d < lo || d >= hi) throw InputError(what + range);
    return static_cast<T>(d);
  }
  throw InputError(what + range);
}

// obj[key] as above, or `fallback` when obj has no such key.
template <typename T>
T JsonIntegerOr(const nlohmann::json& obj, const char* key, T fallback, const std::string& what) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  return JsonInteger<T>(obj.at(key), what + " '" + key + "'");
}

}  // namespace hullcap
