// Fuzz target: a session's silhouettes/keying.json ("hullcap-keying/1", LoadKeyingReport).
// Contract: the file is read or refused with InputError; nothing else may escape.
#include "capture/keying/keying_report.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hullcap::fuzz::WriteScratchFile("keying.json", data, size);
  try {
    const hullcap::keying::KeyingReport report = hullcap::keying::LoadKeyingReport(path);
    // What the carver asks of it for every silhouette.
    for (const auto& camera : report.cameras) report.Flags(camera.camera, report.first_frame);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
