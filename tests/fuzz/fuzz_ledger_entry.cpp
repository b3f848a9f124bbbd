// Fuzz target: frame ledger records ("hullcap-frame-record/1", ParseLedgerEntry).
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "studio_app/distributed/frame_ledger.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::distributed::ParseLedgerEntry(text, "fuzz/frame_records/000000.json");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
