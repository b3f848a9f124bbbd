// Scratch files for fuzz targets whose reader takes only a path: the input's bytes are written to a
// file in a folder private to this process (removed when it exits), so targets never share files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hullcap::fuzz {

// The process's scratch folder ($TMPDIR or /tmp, "hullcap-fuzz-<pid>"), created on first use.
const std::string& ScratchDir();

// Writes `size` bytes to <ScratchDir>/<name> (replacing it) and returns the path.
std::string WriteScratchFile(const std::string& name, const std::uint8_t* data, std::size_t size);
std::string WriteScratchFile(const std::string& name, const std::string& text);

}  // namespace hullcap::fuzz
