// Fuzz target: CMU Panoptic Studio calibration JSON (ImportPanoptic).
// Contract: the file imports or is refused with InputError; nothing else may escape.
#include "rigs/calibration/rig_interchange.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hullcap::fuzz::WriteScratchFile("calibration_fuzz.json", data, size);
  try {
    hullcap::ImportPanoptic(path, hullcap::RigImportOptions{});
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
