#include "common/image_codec.h"

#include "common/input_error.h"

#include <opencv2/core.hpp>

#include <png.h>
#include <zlib.h>

// jpeglib.h needs FILE and size_t declared first.
#include <cstdio>
#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstdlib>
#include <cstring>

namespace hullcap {

namespace {

// OpenCV's limits on a decoded image (CV_IO_MAX_IMAGE_WIDTH/HEIGHT/PIXELS): a header claiming more
// is refused before anything is allocated.
constexpr std::uint64_t kMaxSide = std::uint64_t(1) << 20;
constexpr std::uint64_t kMaxPixels = std::uint64_t(1) << 30;

bool SizeAllowed(std::uint64_t w, std::uint64_t h, std::string* why) {
  if (w == 0 || h == 0 || w > kMaxSide || h > kMaxSide || w * h > kMaxPixels) {
    *why = "its header states " + std::to_string(w) + "x" + std::to_string(h) + ", beyond what is decoded";
    return false;
  }
  return true;
}

bool LittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// ---- libpng: errors long-jump back to the setjmp of the function that called libpng; no object
// with a destructor is created between that setjmp and the libpng calls, so none is skipped.

struct PngIo {
  const std::uint8_t* data = nullptr;  // reading
  std::size_t size = 0, pos = 0;
  std::vector<std::uint8_t>* out = nullptr;  // writing
  char message[200] = {};
};

void PngError(png_structp png, png_const_charp msg) {
  auto* io = static_cast<PngIo*>(png_get_error_ptr(png));
  std::snprintf(io->message, sizeof io->message, "%s", msg ? msg : "libpng error");
  png_longjmp(png, 1);
}
void PngWarning(png_structp, png_const_charp) {}  // a warning does not fail the image; nothing to print

void PngRead(png_structp png, png_bytep dst, png_size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  if (io->size - io->pos < n) png_error(png, "the data ends before the image does");
  std::memcpy(dst, io->data + io->pos, n);
  io->pos += n;
}
void PngWrite(png_structp png, png_bytep src, png_size_t n) {
  auto* io = static_cast<PngIo*>(png_get_io_ptr(png));
  io->out->insert(io->out->end(), src, src + n);
}
void PngFlush(png_structp) {}

// The calls of OpenCV 4.6's PngEncoder::write (modules/imgcodecs/src/grfmt_png.cpp), in its order.
bool WritePng(const cv::Mat& img, int compression, const std::vector<png_bytep>& rows, PngIo* io) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, io, PngError, PngWarning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  volatile bool ok = false;
  if (info && setjmp(png_jmpbuf(png)) == 0) {
    png_set_write_fn(png, io, PngWrite, PngFlush);
    if (compression >= 0) {
      png_set_compression_level(png, compression);
      png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
    } else {
      png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
      png_set_compression_level(png, Z_BEST_SPEED);
      png_set_compression_strategy(png, Z_RLE);
    }
    const int channels = img.channels();
    png_set_IHDR(png, info, png_uint_32(img.cols), png_uint_32(img.rows), img.depth() == CV_8U ? 8 : 16,
                 channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_set_bgr(png);
    if (LittleEndian()) png_set_swap(png);
    png_write_image(png, const_cast<png_bytepp>(rows.data()));
    png_write_end(png, info);
    ok = true;
  }
  png_destroy_write_struct(&png, info ? &info : nullptr);
  return ok;
}

// The output type for `mode` of a PNG whose header says so (OpenCV's PngDecoder::readHeader and
// imread's conversion of the type by the flags).
int PngMatType(int color_type, int bit_depth, bool has_trns, int mode) {
  int cn = 1;
  if (color_type == PNG_COLOR_TYPE_RGB || color_type == PNG_COLOR_TYPE_PALETTE) cn = has_trns ? 4 : 3;
  else if (color_type == PNG_COLOR_TYPE_GRAY_ALPHA || color_type == PNG_COLOR_TYPE_RGB_ALPHA) cn = 4;
  int depth = bit_depth == 16 ? CV_16U : CV_8U;
  if (mode != kDecodeUnchanged) {
    depth = CV_8U;
    cn = mode == kDecodeColour ? 3 : 1;
  }
  return CV_MAKETYPE(depth, cn);
}

// Reads the header; *type is the Mat type to decode into. The transformations are set up as
// OpenCV 4.6's PngDecoder::readData does, so the pixels are its pixels.
bool ReadPngHeader(png_structp png, png_infop info, int mode, int* type, std::uint32_t* w, std::uint32_t* h) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_read_info(png, info);
  png_uint_32 wd = 0, ht = 0;
  int bit_depth = 0, color_type = 0;
  png_get_IHDR(png, info, &wd, &ht, &bit_depth, &color_type, nullptr, nullptr, nullptr);
  png_bytep trans = nullptr;
  int num_trans = 0;
  png_color_16p trans_values = nullptr;
  bool has_trns = false;
  if (color_type == PNG_COLOR_TYPE_RGB || color_type == PNG_COLOR_TYPE_PALETTE) {
    png_get_tRNS(png, info, &trans, &num_trans, &trans_values);
    has_trns = num_trans > 0;
  }
  *type = PngMatType(color_type, bit_depth, has_trns, mode);
  *w = wd;
  *h = ht;
  const int depth = CV_MAT_DEPTH(*type), cn = CV_MAT_CN(*type);
  if (depth == CV_8U && bit_depth == 16) png_set_strip_16(png);
  else if (LittleEndian()) png_set_swap(png);
  if (cn < 4) png_set_strip_alpha(png);
  else png_set_tRNS_to_alpha(png);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((color_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  const bool colour = cn > 1;
  if ((color_type & PNG_COLOR_MASK_COLOR) && colour) png_set_bgr(png);
  else if (colour) png_set_gray_to_rgb(png);
  else png_set_rgb_to_gray(png, 1, 0.299, 0.587);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  return true;
}

bool ReadPngRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

cv::Mat DecodePng(const std::uint8_t* data, std::size_t size, int mode, std::string* why) {
  PngIo io;
  io.data = data;
  io.size = size;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &io, PngError, PngWarning);
  if (!png) {
    *why = "out of memory";
    return cv::Mat();
  }
  png_infop info = png_create_info_struct(png);
  cv::Mat img;
  std::vector<png_bytep> rows;
  int type = 0;
  std::uint32_t w = 0, h = 0;
  bool ok = info != nullptr;
  if (!ok) *why = "out of memory";
  if (ok) {
    png_set_read_fn(png, &io, PngRead);
    ok = ReadPngHeader(png, info, mode, &type, &w, &h);
    if (!ok) *why = io.message;
  }
  if (ok && !SizeAllowed(w, h, why)) ok = false;
  if (ok) {
    try {
      img.create(int(h), int(w), type);
      rows.resize(h);
    } catch (...) {  // no memory: libpng's structures are freed before the error goes on
      png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
      throw;
    }
    for (std::uint32_t y = 0; y < h; ++y) rows[y] = img.ptr<png_byte>(int(y));
    ok = ReadPngRows(png, info, rows.data());
    if (!ok) *why = io.message;
  }
  png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
  if (!ok) img.release();
  return img;
}

// ---- libjpeg: the same pattern, through the error manager's jump buffer.

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = {};
};

void JpegExit(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}
// Warnings (corrupt data, a premature end) do not fail the image, as in OpenCV; nothing to print.
void JpegOutputMessage(j_common_ptr) {}

// The settings of OpenCV 4.6's JpegEncoder::write (grfmt_jpeg.cpp) with its defaults: libjpeg's
// defaults (4:2:0), the quality limited to baseline tables, no progression, no optimised Huffman
// tables. libjpeg-turbo reads BGR(A) directly, the same colour conversion as OpenCV's RGB rows.
bool WriteJpeg(const cv::Mat& img, int quality, unsigned char** buf, unsigned long* len, char* message) {
  jpeg_compress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegExit;
  err.mgr.output_message = JpegOutputMessage;
  jpeg_create_compress(&cinfo);
  if (setjmp(err.jump) != 0) {
    std::snprintf(message, JMSG_LENGTH_MAX, "%s", err.message);
    jpeg_destroy_compress(&cinfo);
    return false;
  }
  jpeg_mem_dest(&cinfo, buf, len);
  const int cn = img.channels();
  cinfo.image_width = JDIMENSION(img.cols);
  cinfo.image_height = JDIMENSION(img.rows);
  cinfo.input_components = cn == 1 ? 1 : cn;
  cinfo.in_color_space = cn == 1 ? JCS_GRAYSCALE : cn == 3 ? JCS_EXT_BGR : JCS_EXT_BGRX;
  jpeg_set_defaults(&cinfo);
  cinfo.restart_interval = 0;
  jpeg_set_quality(&cinfo, quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  for (int y = 0; y < img.rows; ++y) {
    JSAMPROW row = const_cast<JSAMPROW>(img.ptr<JSAMPLE>(y));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  return true;
}

bool ReadJpegHeader(jpeg_decompress_struct* cinfo, JpegError* err, int mode, int* type) {
  if (setjmp(err->jump) != 0) return false;
  jpeg_read_header(cinfo, TRUE);
  const int header_cn = cinfo->num_components > 1 ? 3 : 1;
  const int cn = mode == kDecodeUnchanged ? header_cn : mode == kDecodeColour ? 3 : 1;
  *type = CV_MAKETYPE(CV_8U, cn);
  if (cinfo->num_components == 4) {
    std::snprintf(err->message, sizeof err->message, "a CMYK JPEG, which is not read");
    return false;
  }
  cinfo->out_color_space = cn == 3 ? JCS_EXT_BGR : JCS_GRAYSCALE;
  cinfo->out_color_components = cn;
  return true;
}

bool ReadJpegRows(jpeg_decompress_struct* cinfo, JpegError* err, cv::Mat* img) {
  if (setjmp(err->jump) != 0) return false;
  jpeg_start_decompress(cinfo);
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = img->ptr<JSAMPLE>(int(cinfo->output_scanline));
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

cv::Mat DecodeJpeg(const std::uint8_t* data, std::size_t size, int mode, std::string* why) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = JpegExit;
  err.mgr.output_message = JpegOutputMessage;
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, data, static_cast<unsigned long>(size));
  cv::Mat img;
  int type = 0;
  bool ok = ReadJpegHeader(&cinfo, &err, mode, &type);
  if (!ok) *why = err.message;
  if (ok && !SizeAllowed(cinfo.image_width, cinfo.image_height, why)) ok = false;
  if (ok) {
    try {
      img.create(int(cinfo.image_height), int(cinfo.image_width), type);
    } catch (...) {  // no memory: libjpeg's structures are freed before the error goes on
      jpeg_destroy_decompress(&cinfo);
      throw;
    }
    ok = ReadJpegRows(&cinfo, &err, &img);
    if (!ok) *why = err.message;
  }
  jpeg_destroy_decompress(&cinfo);
  if (!ok) img.release();
  return img;
}

void CheckEncodable(const cv::Mat& image, const char* format, bool sixteen_bits) {
  const bool depth_ok = image.depth() == CV_8U || (sixteen_bits && image.depth() == CV_16U);
  const int cn = image.channels();
  if (image.empty() || !depth_ok || (cn != 1 && cn != 3 && cn != 4))
    throw InputError(std::string("a ") + format + " needs a non-empty " + (sixteen_bits ? "8- or 16-bit" : "8-bit") +
                     " image of 1, 3 or 4 channels");
}

}  // namespace

std::vector<std::uint8_t> EncodePng(const cv::Mat& image, int compression) {
  CheckEncodable(image, "PNG", true);
  if (compression < -1 || compression > 9) throw InputError("PNG compression must be in [0, 9] (or -1: fastest)");
  std::vector<png_bytep> rows(std::size_t(image.rows));
  for (int y = 0; y < image.rows; ++y) rows[std::size_t(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  std::vector<std::uint8_t> out;
  PngIo io;
  io.out = &out;
  if (!WritePng(image, compression, rows, &io))
    throw InputError("could not encode a " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     " PNG (" + io.message + ")");
  return out;
}

std::vector<std::uint8_t> EncodeJpeg(const cv::Mat& image, int quality) {
  CheckEncodable(image, "JPEG", false);
  quality = std::min(std::max(quality, 0), 100);
  unsigned char* buf = nullptr;
  unsigned long len = 0;
  char message[JMSG_LENGTH_MAX] = {};
  const bool ok = WriteJpeg(image, quality, &buf, &len, message);
  std::vector<std::uint8_t> out;
  if (ok && buf) out.assign(buf, buf + len);
  std::free(buf);
  if (!ok)
    throw InputError("could not encode a " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     " JPEG (" + message + ")");
  return out;
}

cv::Mat DecodeImage(const std::uint8_t* data, std::size_t size, int mode, std::string* why) {
  std::string local;
  std::string* reason = why ? why : &local;
  reason->clear();
  if (mode != kDecodeUnchanged && mode != kDecodeGrey && mode != kDecodeColour) {
    *reason = "an unknown decode mode " + std::to_string(mode);
    return cv::Mat();
  }
  static const std::uint8_t kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size >= 8 && std::memcmp(data, kPng, 8) == 0) return DecodePng(data, size, mode, reason);
  if (size >= 3 && data[0] == 0xff && data[1] == 0xd8 && data[2] == 0xff) return DecodeJpeg(data, size, mode, reason);
  *reason = "neither a PNG nor a JPEG";
  return cv::Mat();
}

}  // namespace hullcap
