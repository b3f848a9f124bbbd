#include "common/grey_png_encode.h"

#include "common/input_error.h"

#include <zlib.h>

#include <cstring>

namespace hullcap {

namespace {
void PutBe32(std::vector<std::uint8_t>* out, std::uint32_t v) {
  const std::uint8_t b[4] = {std::uint8_t(v >> 24), std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
  out->insert(out->end(), b, b + 4);
}

void PutChunk(std::vector<std::uint8_t>* out, const char* type, const std::uint8_t* data, std::size_t size) {
  PutBe32(out, std::uint32_t(size));
  const std::size_t start = out->size();
  out->insert(out->end(), type, type + 4);
  if (size) out->insert(out->end(), data, data + size);
  PutBe32(out, std::uint32_t(::crc32(0L, out->data() + start, uInt(size + 4))));
}
}  // namespace

std::vector<std::uint8_t> EncodeGreyPng(const cv::Mat& grey, int compression) {
  if (grey.empty() || grey.type() != CV_8UC1) throw InputError("a grey PNG needs a non-empty 8-bit single-channel image");
  if (compression < 0 || compression > 9) throw InputError("PNG compression must be in [0, 9]");
  const std::size_t w = std::size_t(grey.cols), h = std::size_t(grey.rows);
  std::vector<std::uint8_t> raw(h * (w + 1));
  for (std::size_t y = 0; y < h; ++y) {
    std::uint8_t* line = raw.data() + y * (w + 1);
    line[0] = 0;  // filter type None
    std::memcpy(line + 1, grey.ptr<std::uint8_t>(int(y)), w);
  }
  // A silhouette is runs of 0 and 255: at the fast levels zlib's run-length strategy (matches at
  // distance 1 only) packs it smaller than its default strategy does, in less than half the time.
  const int strategy = compression >= 1 && compression <= kGreyPngRunLengthMaxLevel ? Z_RLE : Z_DEFAULT_STRATEGY;
  z_stream z{};
  if (deflateInit2(&z, compression, Z_DEFLATED, 15, 8, strategy) != Z_OK)
    throw InputError("could not start compressing a " + std::to_string(w) + "x" + std::to_string(h) + " image");
  std::vector<std::uint8_t> packed(deflateBound(&z, uLong(raw.size())));
  z.next_in = raw.data();
  z.avail_in = uInt(raw.size());
  z.next_out = packed.data();
  z.avail_out = uInt(packed.size());
  const int status = deflate(&z, Z_FINISH);
  const std::size_t packed_size = z.total_out;
  deflateEnd(&z);
  if (status != Z_STREAM_END)
    throw InputError("could not compress a " + std::to_string(w) + "x" + std::to_string(h) + " image");
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  out.reserve(8 + 25 + 12 + packed_size + 12);
  std::uint8_t header[13];
  const std::uint32_t dims[2] = {std::uint32_t(w), std::uint32_t(h)};
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 4; ++i) header[4 * k + i] = std::uint8_t(dims[k] >> (24 - 8 * i));
  header[8] = 8;    // bit depth
  header[9] = 0;    // colour type: grey
  header[10] = 0;   // deflate
  header[11] = 0;   // adaptive filtering (method 0)
  header[12] = 0;   // not interlaced
  PutChunk(&out, "IHDR", header, sizeof header);
  PutChunk(&out, "IDAT", packed.data(), packed_size);
  PutChunk(&out, "IEND", nullptr, 0);
  return out;
}

}  // namespace hullcap
