// Writing and reading hull meshes as PLY (binary) and OBJ through OpenMesh (kept inside mesh_io.cpp).
#pragma once

#include "carve/carve_result.h"

#include <string>

namespace hullcap {

// The format follows the extension (".ply" binary little-endian, ".obj"). Written atomically.
// Throws InputError naming the file when it cannot be written.
void SaveMesh(const HullMesh& mesh, const std::string& path);
// Throws InputError naming the file when it cannot be read.
HullMesh LoadMesh(const std::string& path);

}  // namespace hullcap
