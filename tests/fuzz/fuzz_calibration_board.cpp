// Fuzz target: the ChArUco board of a calibration session (ParseCalibrationBoard).
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "rigs/calibration/calibration_board.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::ParseCalibrationBoard(text, "fuzz/session.json calibration_board");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
