// The video module (capture/video_file.h): cv::VideoCapture and cv::VideoWriter with the FFmpeg
// backend behind the reader and writer interfaces. The only code linking opencv_videoio; hullcap
// loads it with dlopen when a video file is first read or written.
#include "capture/video_file.h"

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace hullcap {
namespace {

class FfmpegReader final : public VideoFileReader {
 public:
  bool Open(const std::string& path, std::string* why) override {
    why->clear();
    try {
      return cap_.open(path, cv::CAP_FFMPEG);
    } catch (const cv::Exception& e) {
      *why = e.what();
      return false;
    }
  }
  int Width() const override { return int(cap_.get(cv::CAP_PROP_FRAME_WIDTH)); }
  int Height() const override { return int(cap_.get(cv::CAP_PROP_FRAME_HEIGHT)); }
  double Fps() const override { return cap_.get(cv::CAP_PROP_FPS); }
  double FrameCount() const override { return cap_.get(cv::CAP_PROP_FRAME_COUNT); }
  double FourCc() const override { return cap_.get(cv::CAP_PROP_FOURCC); }
  bool Grab() override {
    try {
      return cap_.grab();
    } catch (const cv::Exception&) {
      return false;
    }
  }
  double PositionMs() const override { return cap_.get(cv::CAP_PROP_POS_MSEC); }
  bool Retrieve(cv::Mat* frame) override {
    try {
      return cap_.retrieve(*frame);
    } catch (const cv::Exception&) {
      return false;
    }
  }

 private:
  // get() is not const in OpenCV's interface; reading a property changes nothing.
  mutable cv::VideoCapture cap_;
};

class FfmpegWriter final : public VideoFileWriter {
 public:
  bool Open(const std::string& path, const std::string& fourcc, double fps, cv::Size size) override {
    if (fourcc.size() != 4) return false;
    try {
      return writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]),
                          fps, size, true);
    } catch (const cv::Exception&) {
      return false;
    }
  }
  void Write(const cv::Mat& bgr) override { writer_.write(bgr); }
  void Close() override { writer_.release(); }

 private:
  cv::VideoWriter writer_;
};

VideoFileReader* NewReader() { return new FfmpegReader(); }
VideoFileWriter* NewWriter() { return new FfmpegWriter(); }

const VideoModuleEntry kEntry = {kVideoModuleVersion, NewReader, NewWriter};

}  // namespace
}  // namespace hullcap

extern "C" __attribute__((visibility("default"))) const hullcap::VideoModuleEntry* hullcap_video_io_entry(int version) {
  return version == hullcap::kVideoModuleVersion ? &hullcap::kEntry : nullptr;
}
