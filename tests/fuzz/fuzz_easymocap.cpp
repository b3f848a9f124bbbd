// Fuzz target: EasyMocap calibrations (intri.yml and extri.yml, OpenCV FileStorage YAML; ImportEasyMocap).
// One input holds both files: intri.yml, then after a line "#extri" (a YAML comment, so each half is
// a YAML file of its own) extri.yml; without that line the same text serves as both.
// Contract: the files import or are refused with InputError; nothing else may escape.
#include "rigs/calibration/rig_interchange.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string marker = "\n#extri\n";
  const std::size_t at = text.find(marker);
  const std::string intri = at == std::string::npos ? text : text.substr(0, at + 1);
  const std::string extri = at == std::string::npos ? text : text.substr(at + 1);
  const std::string intri_path = hullcap::fuzz::WriteScratchFile("intri.yml", intri);
  const std::string extri_path = hullcap::fuzz::WriteScratchFile("extri.yml", extri);
  try {
    hullcap::ImportEasyMocap(intri_path, extri_path, hullcap::RigImportOptions{});
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
