#include "capture/pixel_format.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace hullcap::capture {

namespace {
struct FormatRow {
  PixelFormat format;
  const char* name;
  std::uint32_t pfnc;
  int bytes;
};
constexpr FormatRow kFormats[] = {
    {PixelFormat::kMono8, "Mono8", 0x01080001u, 1},       {PixelFormat::kBayerRG8, "BayerRG8", 0x01080009u, 1},
    {PixelFormat::kBayerGR8, "BayerGR8", 0x01080008u, 1}, {PixelFormat::kBayerGB8, "BayerGB8", 0x0108000Au, 1},
    {PixelFormat::kBayerBG8, "BayerBG8", 0x0108000Bu, 1}, {PixelFormat::kRGB8, "RGB8", 0x02180014u, 3},
};
const FormatRow& Row(PixelFormat f) {
  for (const FormatRow& r : kFormats)
    if (r.format == f) return r;
  throw std::logic_error("unknown pixel format");
}
}  // namespace

const char* PixelFormatName(PixelFormat f) { return Row(f).name; }

bool ParsePixelFormat(const std::string& name, PixelFormat* out) {
  for (const FormatRow& r : kFormats)
    if (name == r.name) {
      *out = r.format;
      return true;
    }
  return false;
}

std::vector<PixelFormat> AllPixelFormats() {
  std::vector<PixelFormat> v;
  for (const FormatRow& r : kFormats) v.push_back(r.format);
  return v;
}

std::string PixelFormatList() {
  std::string s;
  for (const FormatRow& r : kFormats) s += (s.empty() ? "" : ", ") + std::string(r.name);
  return s;
}

std::uint32_t PfncCode(PixelFormat f) { return Row(f).pfnc; }

bool FromPfncCode(std::uint32_t code, PixelFormat* out) {
  for (const FormatRow& r : kFormats)
    if (r.pfnc == code) {
      *out = r.format;
      return true;
    }
  return false;
}

int BytesPerPixel(PixelFormat f) { return Row(f).bytes; }

std::size_t FrameBytes(int width, int height, PixelFormat f) {
  return std::size_t(width) * std::size_t(height) * std::size_t(BytesPerPixel(f));
}

bool IsBayer(PixelFormat f) {
  return f == PixelFormat::kBayerRG8 || f == PixelFormat::kBayerGR8 || f == PixelFormat::kBayerGB8 ||
         f == PixelFormat::kBayerBG8;
}

const char* DemosaicName(Demosaic d) {
  switch (d) {
    case Demosaic::kBilinear: return "bilinear";
    case Demosaic::kEdgeAware: return "edge_aware";
    case Demosaic::kVng: return "vng";
  }
  return "bilinear";
}

bool ParseDemosaic(const std::string& name, Demosaic* out) {
  for (Demosaic d : {Demosaic::kBilinear, Demosaic::kEdgeAware, Demosaic::kVng})
    if (name == DemosaicName(d)) {
      *out = d;
      return true;
    }
  return false;
}

int OpenCvDemosaicCode(PixelFormat bayer, Demosaic method) {
  // SFNC names the first row's first two pixels, OpenCV the second row's second and third.
  switch (bayer) {
    case PixelFormat::kBayerRG8:
      return method == Demosaic::kBilinear ? cv::COLOR_BayerBG2BGR
             : method == Demosaic::kEdgeAware ? cv::COLOR_BayerBG2BGR_EA
                                              : cv::COLOR_BayerBG2BGR_VNG;
    case PixelFormat::kBayerGR8:
      return method == Demosaic::kBilinear ? cv::COLOR_BayerGB2BGR
             : method == Demosaic::kEdgeAware ? cv::COLOR_BayerGB2BGR_EA
                                              : cv::COLOR_BayerGB2BGR_VNG;
    case PixelFormat::kBayerGB8:
      return method == Demosaic::kBilinear ? cv::COLOR_BayerGR2BGR
             : method == Demosaic::kEdgeAware ? cv::COLOR_BayerGR2BGR_EA
                                              : cv::COLOR_BayerGR2BGR_VNG;
    case PixelFormat::kBayerBG8:
      return method == Demosaic::kBilinear ? cv::COLOR_BayerRG2BGR
             : method == Demosaic::kEdgeAware ? cv::COLOR_BayerRG2BGR_EA
                                              : cv::COLOR_BayerRG2BGR_VNG;
    default: throw std::logic_error("OpenCvDemosaicCode: not a Bayer format");
  }
}

int BayerChannelAt(PixelFormat bayer, int x, int y) {
  // First-row colours (even y) at even and odd x, then second-row colours.
  const int odd_x = x & 1, odd_y = y & 1;
  static const int kR = 2, kG = 1, kB = 0;
  int pattern[2][2];
  switch (bayer) {
    case PixelFormat::kBayerRG8: pattern[0][0] = kR, pattern[0][1] = kG, pattern[1][0] = kG, pattern[1][1] = kB; break;
    case PixelFormat::kBayerGR8: pattern[0][0] = kG, pattern[0][1] = kR, pattern[1][0] = kB, pattern[1][1] = kG; break;
    case PixelFormat::kBayerGB8: pattern[0][0] = kG, pattern[0][1] = kB, pattern[1][0] = kR, pattern[1][1] = kG; break;
    case PixelFormat::kBayerBG8: pattern[0][0] = kB, pattern[0][1] = kG, pattern[1][0] = kG, pattern[1][1] = kR; break;
    default: throw std::logic_error("BayerChannelAt: not a Bayer format");
  }
  return pattern[odd_y][odd_x];
}

void RawToBgr(const std::uint8_t* data, int width, int height, PixelFormat f, cv::Mat& bgr, Demosaic method) {
  bgr.create(height, width, CV_8UC3);  // no-op when the size and type already match
  switch (f) {
    case PixelFormat::kMono8: {
      const cv::Mat gray(height, width, CV_8UC1, const_cast<std::uint8_t*>(data));
      cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
      return;
    }
    case PixelFormat::kRGB8: {
      const cv::Mat rgb(height, width, CV_8UC3, const_cast<std::uint8_t*>(data));
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      return;
    }
    default: {
      const cv::Mat mosaic(height, width, CV_8UC1, const_cast<std::uint8_t*>(data));
      cv::cvtColor(mosaic, bgr, OpenCvDemosaicCode(f, method));
      // OpenCV copies the outermost rows and columns from their neighbours; put the recorded
      // samples back, so every measured value survives (Bayer -> BGR -> Bayer is lossless).
      auto restore = [&](int x, int y) {
        bgr.at<cv::Vec3b>(y, x)[BayerChannelAt(f, x, y)] = data[std::size_t(y) * std::size_t(width) + std::size_t(x)];
      };
      for (int x = 0; x < width; ++x) {
        restore(x, 0);
        if (height > 1) restore(x, height - 1);
      }
      for (int y = 1; y + 1 < height; ++y) {
        restore(0, y);
        if (width > 1) restore(width - 1, y);
      }
      return;
    }
  }
}

void BgrToRaw(const cv::Mat& bgr, PixelFormat f, std::uint8_t* raw) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("BgrToRaw: image must be CV_8UC3 (BGR)");
  const int w = bgr.cols, h = bgr.rows;
  switch (f) {
    case PixelFormat::kMono8: {
      cv::Mat gray(h, w, CV_8UC1, raw);
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      return;
    }
    case PixelFormat::kRGB8: {
      cv::Mat rgb(h, w, CV_8UC3, raw);
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      return;
    }
    default: {
      // Channel of the even/odd sites of the first and second row.
      const int c00 = BayerChannelAt(f, 0, 0), c01 = BayerChannelAt(f, 1, 0);
      const int c10 = BayerChannelAt(f, 0, 1), c11 = BayerChannelAt(f, 1, 1);
      for (int y = 0; y < h; ++y) {
        const std::uint8_t* src = bgr.ptr<std::uint8_t>(y);
        std::uint8_t* dst = raw + std::size_t(y) * std::size_t(w);
        const int ce = (y & 1) ? c10 : c00, co = (y & 1) ? c11 : c01;
        int x = 0;
        for (; x + 1 < w; x += 2) {
          dst[x] = src[3 * x + ce];
          dst[x + 1] = src[3 * (x + 1) + co];
        }
        if (x < w) dst[x] = src[3 * x + ce];
      }
      return;
    }
  }
}

}  // namespace hullcap::capture
