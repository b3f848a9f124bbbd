// Fuzz target: Pose2Sim / Anipose calibration TOML (ImportCalibrationToml).
// Contract: the file imports or is refused with InputError; nothing else may escape.
#include "rigs/calibration/rig_interchange.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hullcap::fuzz::WriteScratchFile("Calib.toml", data, size);
  try {
    hullcap::ImportCalibrationToml(path, hullcap::RigImportOptions{});
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
