// Fuzz target: camera images and silhouettes as the session reader opens them (ReadImageFile with the
// rig camera's size). The format follows the file's first bytes, so the input is written as .png
// when it starts like a PNG and as .jpg otherwise.
// Contract: every outcome is a status (ok, unreadable, wrong size); ReadImageFile documents no
// exception, so nothing may escape, and a header claiming a huge image must not be decoded.
#include "common/image_file.h"

#include "tests/fuzz/fuzz_support.h"

#include <opencv2/imgcodecs.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool png = size >= 4 && std::memcmp(data, "\x89PNG", 4) == 0;
  const std::string path = hullcap::fuzz::WriteScratchFile(png ? "000000.png" : "000000.jpg", data, size);
  // The seeds are 16 x 12: the size a rig camera of the corpus has. Colour frames and grey masks.
  hullcap::ReadImageFile(path, cv::IMREAD_COLOR, 16, 12);
  hullcap::ReadImageFile(path, cv::IMREAD_GRAYSCALE, 16, 12);
  return 0;
}
