// Fuzz target: a frame entry of carve.json, the carve summary (FrameCarveRecordFromJson).
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "carve/session_carver.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::FrameCarveRecordFromJson(text, "fuzz/hulls/carve.json frame entry");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
