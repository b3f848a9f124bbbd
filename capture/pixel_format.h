// Sensor pixel formats the studio records, and their conversion to and from BGR images.
//
// Names follow GenICam SFNC/PFNC ("Mono8", "BayerRG8", "RGB8"). SFNC names a Bayer pattern by the
// colours of the first two pixels of the first row (BayerRG8 = R G / G B); OpenCV names it by the
// second and third pixel of the second row, so SFNC BayerRG8 is OpenCV's COLOR_BayerBG2BGR, GR8 is
// GB2BGR, GB8 is GR2BGR and BG8 is RG2BGR (OpenCvDemosaicCode).
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::capture {

enum class PixelFormat { kMono8, kBayerRG8, kBayerGR8, kBayerGB8, kBayerBG8, kRGB8 };

const char* PixelFormatName(PixelFormat f);  // "Mono8", "BayerRG8", "BayerGR8", "BayerGB8", "BayerBG8", "RGB8"
// Parses an SFNC name; returns false for a name hullcap does not record.
bool ParsePixelFormat(const std::string& name, PixelFormat* out);
std::vector<PixelFormat> AllPixelFormats();
std::string PixelFormatList();  // "Mono8, BayerRG8, ..." for messages

std::uint32_t PfncCode(PixelFormat f);  // GenICam PFNC code, e.g. 0x01080001 for Mono8
bool FromPfncCode(std::uint32_t code, PixelFormat* out);

int BytesPerPixel(PixelFormat f);  // 1, or 3 for RGB8
std::size_t FrameBytes(int width, int height, PixelFormat f);
bool IsBayer(PixelFormat f);

enum class Demosaic {
  kBilinear,   // OpenCV COLOR_Bayer..2BGR: keeps every recorded sample exactly (borders included)
  kEdgeAware,  // COLOR_Bayer..2BGR_EA
  kVng,        // COLOR_Bayer..2BGR_VNG (slow)
};
const char* DemosaicName(Demosaic d);  // "bilinear", "edge_aware", "vng"
bool ParseDemosaic(const std::string& name, Demosaic* out);

// The OpenCV cvtColor code that turns an SFNC Bayer format into BGR.
int OpenCvDemosaicCode(PixelFormat bayer, Demosaic method = Demosaic::kBilinear);

// Sensor data (FrameBytes(width, height, f) bytes, rows packed) to BGR CV_8UC3. `bgr` is reused
// when it already has the right size and type, so a caller that keeps it allocates nothing.
void RawToBgr(const std::uint8_t* data, int width, int height, PixelFormat f, cv::Mat& bgr,
              Demosaic method = Demosaic::kBilinear);

// BGR CV_8UC3 to sensor data, as a camera's sensor would record the scene: Mono8 = luma
// (cvtColor BGR2GRAY), Bayer = the one colour of each site, RGB8 = channels in R, G, B order.
// `raw` must hold FrameBytes(bgr.cols, bgr.rows, f) bytes.
void BgrToRaw(const cv::Mat& bgr, PixelFormat f, std::uint8_t* raw);

// The colour channel (0 = B, 1 = G, 2 = R, BGR order) an SFNC Bayer pattern samples at (x, y).
int BayerChannelAt(PixelFormat bayer, int x, int y);

}  // namespace hullcap::capture
