// Fuzz target: hull meshes (LoadMesh, PLY or OBJ through OpenMesh). The reader picks the parser by
// extension, so an input starting with "ply" is written as .ply and anything else as .obj.
// Contract: the file is read or refused with InputError; nothing else may escape.
#include "carve/mesh_io.h"

#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool ply = size >= 3 && std::memcmp(data, "ply", 3) == 0;
  const std::string path = hullcap::fuzz::WriteScratchFile(ply ? "000000.ply" : "000000.obj", data, size);
  try {
    hullcap::LoadMesh(path);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
