// Whether a path lies inside a folder on disk, both made canonical (symbolic links resolved): how
// hullcap tells a program run from its build tree from an installed or copied one, which must not
// take the build tree's files.
#pragma once

#include <filesystem>

namespace hullcap {

// False when either path cannot be made canonical or `tree` is empty.
bool PathWithin(const std::filesystem::path& path, const std::filesystem::path& tree);

}  // namespace hullcap
