// Fuzz target: the messages MPI ranks send each other (wire_format.h decoders). The first byte picks
// the decoder: unit records, rank statistics or an integer list.
// Contract: the decoders document std::runtime_error for bytes cut short or malformed; nothing else
// (std::bad_alloc from a claimed count, std::length_error, ...) may escape.
#include "studio_app/distributed/wire_format.h"

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <typeinfo>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: hullcap::distributed::DecodeUnitRecords(bytes); break;
      case 1: hullcap::distributed::DecodeRankStats(bytes); break;
      default: hullcap::distributed::DecodeInts(bytes); break;
    }
  } catch (const std::runtime_error& e) {
    // Exactly the documented type: a subclass (std::range_error, ...) would be a different failure.
    if (typeid(e) != typeid(std::runtime_error)) throw;
  }
  return 0;
}
