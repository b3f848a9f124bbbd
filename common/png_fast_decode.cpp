#include "common/png_fast_decode.h"

#include "common/image_codec.h"

#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace hullcap {

namespace {
std::uint32_t Be32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]);
}

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

libdeflate_decompressor* ThreadDecompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> d(libdeflate_alloc_decompressor());
  return d.get();
}

int Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Undoes one grey row's filter in place (PNG specification, section 9); prev is the row above,
// decoded (zeros for the first row). The left byte is carried in a register: through memory each
// byte would wait for the store of the one before. False for an unknown filter type.
bool UnfilterGrey(int type, std::uint8_t* row, const std::uint8_t* prev, std::size_t stride) {
  unsigned left = 0;
  switch (type) {
    case 0: return true;
    case 1:
      for (std::size_t i = 0; i < stride; ++i) row[i] = std::uint8_t(left = (row[i] + left) & 255u);
      return true;
    case 2:
      for (std::size_t i = 0; i < stride; ++i) row[i] = std::uint8_t(row[i] + prev[i]);
      return true;
    case 3:
      for (std::size_t i = 0; i < stride; ++i) row[i] = std::uint8_t(left = (row[i] + ((left + prev[i]) >> 1)) & 255u);
      return true;
    case 4: {
      unsigned upleft = 0;
      for (std::size_t i = 0; i < stride; ++i) {
        const unsigned up = prev[i];
        row[i] = std::uint8_t(left = (row[i] + unsigned(Paeth(int(left), int(up), int(upleft)))) & 255u);
        upleft = up;
      }
      return true;
    }
  }
  return false;
}

// Undoes one RGB row's filter and writes it as BGR: the filters work channel by channel, so they
// commute with the swap, and prev is the BGR row above (zeros for the first row). One pass, the
// left pixel in registers. False for an unknown filter type.
bool UnfilterRgbToBgr(int type, const std::uint8_t* src, std::uint8_t* dst, const std::uint8_t* prev,
                      std::size_t width) {
  unsigned l0 = 0, l1 = 0, l2 = 0;  // the pixel to the left, BGR
  switch (type) {
    case 0:
      for (std::size_t x = 0; x < width; ++x, src += 3, dst += 3) dst[0] = src[2], dst[1] = src[1], dst[2] = src[0];
      return true;
    case 1:
      for (std::size_t x = 0; x < width; ++x, src += 3, dst += 3) {
        dst[0] = std::uint8_t(l0 = (src[2] + l0) & 255u);
        dst[1] = std::uint8_t(l1 = (src[1] + l1) & 255u);
        dst[2] = std::uint8_t(l2 = (src[0] + l2) & 255u);
      }
      return true;
    case 2:
      for (std::size_t x = 0; x < width; ++x, src += 3, dst += 3, prev += 3) {
        dst[0] = std::uint8_t(src[2] + prev[0]);
        dst[1] = std::uint8_t(src[1] + prev[1]);
        dst[2] = std::uint8_t(src[0] + prev[2]);
      }
      return true;
    case 3:
      for (std::size_t x = 0; x < width; ++x, src += 3, dst += 3, prev += 3) {
        dst[0] = std::uint8_t(l0 = (src[2] + ((l0 + prev[0]) >> 1)) & 255u);
        dst[1] = std::uint8_t(l1 = (src[1] + ((l1 + prev[1]) >> 1)) & 255u);
        dst[2] = std::uint8_t(l2 = (src[0] + ((l2 + prev[2]) >> 1)) & 255u);
      }
      return true;
    case 4: {
      unsigned u0 = 0, u1 = 0, u2 = 0;  // the pixel above-left
      for (std::size_t x = 0; x < width; ++x, src += 3, dst += 3, prev += 3) {
        const unsigned a0 = prev[0], a1 = prev[1], a2 = prev[2];
        dst[0] = std::uint8_t(l0 = (src[2] + unsigned(Paeth(int(l0), int(a0), int(u0)))) & 255u);
        dst[1] = std::uint8_t(l1 = (src[1] + unsigned(Paeth(int(l1), int(a1), int(u1)))) & 255u);
        dst[2] = std::uint8_t(l2 = (src[0] + unsigned(Paeth(int(l2), int(a2), int(u2)))) & 255u);
        u0 = a0, u1 = a1, u2 = a2;
      }
      return true;
    }
  }
  return false;
}
}  // namespace

bool DecodePngFast(const std::uint8_t* data, std::size_t size, int flags, cv::Mat* image) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size < 8 + 25 + 12 || std::memcmp(data, kSignature, 8) != 0) return false;
  std::size_t pos = 8;
  std::uint32_t width = 0, height = 0;
  int colour = -1;
  std::vector<std::uint8_t> joined;  // the IDAT chunks' data when there are several
  const std::uint8_t* stream = nullptr;
  std::size_t stream_size = 0;
  int idat_chunks = 0;
  bool ended = false;
  for (int index = 0; pos + 12 <= size; ++index) {
    const std::uint32_t length = Be32(data + pos);
    if (length > size - pos - 12) return false;
    const std::uint8_t* type = data + pos + 4;
    const std::uint8_t* body = data + pos + 8;
    if (libdeflate_crc32(0, type, length + 4) != Be32(body + length)) return false;
    if (std::memcmp(type, "IHDR", 4) == 0) {
      if (index != 0 || length != 13) return false;
      width = Be32(body);
      height = Be32(body + 4);
      // bit depth 8; colour type 0 (grey) or 2 (RGB); compression, filter method 0; not interlaced
      if (body[8] != 8 || (body[9] != 0 && body[9] != 2) || body[10] != 0 || body[11] != 0 || body[12] != 0) return false;
      colour = body[9];
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      if (index == 0) return false;  // other chunks between IDATs are declined below
      if (idat_chunks++ == 0) {
        stream = body;
        stream_size = length;
      } else {
        if (idat_chunks == 2) joined.assign(stream, stream + stream_size);
        joined.insert(joined.end(), body, body + length);
      }
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      if (length != 0) return false;
      ended = true;
      pos += 12;
      break;
    } else {
      return false;  // any other chunk (palette, transparency, gamma, text, EXIF, ...): OpenCV's part
    }
    pos += 12 + length;
  }
  if (!ended || colour < 0 || idat_chunks == 0 || pos != size) return false;
  if (width == 0 || height == 0 || width > 65535 || height > 65535) return false;
  if (idat_chunks > 1) {
    stream = joined.data();
    stream_size = joined.size();
  }
  const int channels = colour == 2 ? 3 : 1;
  int out_channels = 0;
  if (flags == kDecodeColour) out_channels = 3;
  else if (flags == kDecodeUnchanged) out_channels = channels;
  else if (flags == kDecodeGrey && channels == 1) out_channels = 1;
  else return false;

  const std::size_t stride = std::size_t(width) * std::size_t(channels);
  // The inflated rows, in a buffer of this thread's kept from image to image (libdeflate fills every
  // byte, checked below; a fresh vector would be zeroed first).
  thread_local std::vector<std::uint8_t> raw;
  raw.resize(std::size_t(height) * (stride + 1));
  std::size_t got = 0;
  if (libdeflate_zlib_decompress(ThreadDecompressor(), stream, stream_size, raw.data(), raw.size(), &got) !=
          LIBDEFLATE_SUCCESS ||
      got != raw.size())
    return false;
  std::vector<std::uint8_t> zeros(std::size_t(width) * 3, 0);
  cv::Mat out(int(height), int(width), out_channels == 3 ? CV_8UC3 : CV_8UC1);
  if (channels == 3) {  // RGB, unfiltered straight into BGR
    for (std::uint32_t y = 0; y < height; ++y) {
      const std::uint8_t* line = raw.data() + std::size_t(y) * (stride + 1);
      const std::uint8_t* prev = y == 0 ? zeros.data() : out.ptr<std::uint8_t>(int(y) - 1);
      if (!UnfilterRgbToBgr(line[0], line + 1, out.ptr<std::uint8_t>(int(y)), prev, width)) return false;
    }
  } else {
    for (std::uint32_t y = 0; y < height; ++y) {
      std::uint8_t* line = raw.data() + std::size_t(y) * (stride + 1);
      const std::uint8_t* prev = y == 0 ? zeros.data() : line - stride;
      if (!UnfilterGrey(line[0], line + 1, prev, stride)) return false;
    }
    for (std::uint32_t y = 0; y < height; ++y) {
      const std::uint8_t* src = raw.data() + std::size_t(y) * (stride + 1) + 1;
      std::uint8_t* dst = out.ptr<std::uint8_t>(int(y));
      if (out_channels == 1) {
        std::memcpy(dst, src, stride);
      } else {  // grey -> BGR
        for (std::uint32_t x = 0; x < width; ++x, dst += 3) dst[0] = dst[1] = dst[2] = src[x];
      }
    }
  }
  *image = std::move(out);
  return true;
}

}  // namespace hullcap
