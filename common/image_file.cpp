#include "common/image_file.h"

#include "common/image_codec.h"
#include "common/png_fast_decode.h"

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <new>
#include <vector>

namespace hullcap {

namespace {

std::string Size(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// The file's bytes; false when it cannot be read whole.
bool ReadBytes(const std::string& path, std::vector<std::uint8_t>* bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  if (size <= 0) return false;
  bytes->resize(std::size_t(size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes->data()), size);
  return in.gcount() == size;
}

}  // namespace

bool ImageHeaderSize(const std::string& path, int* width, int* height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::array<unsigned char, 24> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const std::streamsize got = in.gcount();
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (got >= 24 && std::equal(kPng, kPng + 8, head.begin())) {
    // The IHDR chunk comes first: width and height, big-endian, at bytes 16 and 20.
    auto be32 = [&](int at) {
      return (std::uint32_t(head[at]) << 24) | (std::uint32_t(head[at + 1]) << 16) | (std::uint32_t(head[at + 2]) << 8) |
             std::uint32_t(head[at + 3]);
    };
    const std::uint32_t w = be32(16), h = be32(20);
    if (w > 0x7fffffffu || h > 0x7fffffffu) return false;
    *width = int(w);
    *height = int(h);
    return true;
  }
  if (got >= 2 && head[0] == 0xff && head[1] == 0xd8) {
    // JPEG: walk the marker segments to the first start-of-frame (SOF0..SOF15 but DHT, JPG, DAC).
    in.clear();
    in.seekg(2);
    for (int guard = 0; guard < 1000; ++guard) {
      int c = in.get();
      while (c == 0xff) c = in.get();
      if (!in) return false;
      const int marker = c;
      if (marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) continue;
      const int hi = in.get(), lo = in.get();
      if (!in) return false;
      const int length = (hi << 8) | lo;
      if (length < 2) return false;
      const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
      if (sof) {
        unsigned char b[5];
        in.read(reinterpret_cast<char*>(b), 5);
        if (in.gcount() != 5) return false;
        *height = (b[1] << 8) | b[2];
        *width = (b[3] << 8) | b[4];
        return true;
      }
      if (marker == 0xd9 || marker == 0xda) return false;  // end of image, start of scan: no frame header
      in.seekg(length - 2, std::ios::cur);
    }
  }
  return false;
}

ImageRead ReadImageFile(const std::string& path, int flags, int expected_width, int expected_height) {
  ImageRead r;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    r.status = ImageReadStatus::kMissing;
    r.why = "missing";
    return r;
  }
  int w = 0, h = 0;
  const bool known = ImageHeaderSize(path, &w, &h);
  if (known && expected_width > 0 && expected_height > 0 && (w != expected_width || h != expected_height)) {
    r.status = ImageReadStatus::kWrongSize;
    r.why = "wrong size " + Size(w, h) + " (its header), the rig says " + Size(expected_width, expected_height);
    return r;
  }
  std::vector<std::uint8_t> bytes;
  if (!ReadBytes(path, &bytes)) {
    r.status = ImageReadStatus::kUnreadable;
    r.why = "unreadable image (the file cannot be read, or is empty)";
    return r;
  }
  // PNGs as hullcap writes them take the fast path (common/png_fast_decode.h); the rest libpng or
  // libjpeg (common/image_codec.h).
  const bool fast = known && DecodePngFast(bytes.data(), bytes.size(), flags, &r.image);
  std::string why;
  try {
    if (!fast) r.image = DecodeImage(bytes, flags, &why);
  } catch (const cv::Exception& e) {
    r.status = ImageReadStatus::kUnreadable;
    r.why = std::string("unreadable image (") + e.err + ")";
    return r;
  } catch (const std::bad_alloc&) {
    r.status = ImageReadStatus::kUnreadable;
    r.why = "unreadable image (no memory to decode it)";
    return r;
  }
  if (r.image.empty()) {
    r.status = ImageReadStatus::kUnreadable;
    r.why = "unreadable or truncated image" + (why.empty() ? std::string() : " (" + why + ")");
    return r;
  }
  if (expected_width > 0 && expected_height > 0 && (r.image.cols != expected_width || r.image.rows != expected_height)) {
    r.status = ImageReadStatus::kWrongSize;
    r.why = "wrong size " + Size(r.image.cols, r.image.rows) + ", the rig says " + Size(expected_width, expected_height);
    r.image.release();
    return r;
  }
  r.status = ImageReadStatus::kOk;
  return r;
}

}  // namespace hullcap
