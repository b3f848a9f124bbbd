// Fuzz target: capture profiles (ParseCaptureProfile).
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "capture/capture_profile.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::capture::ParseCaptureProfile(text, "fuzz/capture_profile.json");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
