// Fuzz target: rig files ("hullcap-rig/1", ParseRig).
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "rigs/rig_io.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    std::vector<std::string> notes;
    hullcap::ParseRig(text, "fuzz/rig.json", &notes);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
