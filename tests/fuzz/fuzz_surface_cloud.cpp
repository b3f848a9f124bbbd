// Fuzz target: hull surface clouds (LoadSurfaceCloud, PLY or PCD through PCL). The reader picks the
// parser by extension, so an input starting with "ply" is written as .ply and anything else as .pcd.
// Contract: the file is read or refused with InputError; nothing else may escape.
#include "carve/surface_cloud_io.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  const std::string path = hullcap::fuzz::WriteScratchFile(ply ? "000000_surface.ply" : "000000_surface.pcd", data, size);
  try {
    hullcap::LoadSurfaceCloud(path);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
