// Fuzz target: hull occupancy files (".occ", "hullcap-occupancy/1", ParseOccupancy: LoadOccupancy's bytes).
// Contract: the bytes parse or are refused with InputError; nothing else may escape.
#include "session/occupancy_io.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::ParseOccupancy(bytes, "fuzz/hulls/000000.occ");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
