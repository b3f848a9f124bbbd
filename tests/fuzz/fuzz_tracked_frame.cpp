// Fuzz target: per-frame pose files ("hullcap-pose/1", ParseTrackedFrame) read against the standard
// synthetic body's model, the model the corpus files were written for.
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "icp/tracking_io.h"

#include "common/input_error.h"
#include "tests/support/synthetic_body.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const hullcap::SyntheticBody body = hullcap::MakeSyntheticBody();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::ParseTrackedFrame(body.model, text, "fuzz/tracking/000000.json");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
