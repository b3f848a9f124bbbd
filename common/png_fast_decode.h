// A fast path for decoding the PNG images hullcap itself writes (common/image_codec.h, the bytes
// OpenCV's encoder wrote: 8-bit grey or RGB, not interlaced, only IHDR, IDAT and IEND chunks):
// libdeflate inflates about twice as fast as zlib inside libpng, and frames are the bulk of what the
// offline stages read. Any other PNG, and any file with a wrong checksum, a short or long image
// stream or a bad row filter, is declined, so the caller decodes it with libpng (damaged files fail
// there). The pixels are libpng's: PNG decoding is exact.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstddef>
#include <cstdint>

namespace hullcap {

// flags: an ImageDecodeMode (common/image_codec.h): kDecodeColour (grey or RGB to BGR), kDecodeUnchanged
// (grey stays one channel, RGB to BGR) or kDecodeGrey (grey files only). Returns false, *image untouched,
// for anything it does not decode.
bool DecodePngFast(const std::uint8_t* data, std::size_t size, int flags, cv::Mat* image);

}  // namespace hullcap
