// Fuzz target: a simulated session's ground_truth/joints.csv (LoadTruthJoints).
// Contract: the file is read or refused with InputError; nothing else may escape.
#include "icp/tracking_accuracy.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hullcap::fuzz::WriteScratchFile("joints.csv", data, size);
  try {
    hullcap::LoadTruthJoints(path);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
