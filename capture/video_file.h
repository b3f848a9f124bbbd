// Reading and writing video files through OpenCV's FFmpeg backend, kept in a module loaded at the
// first use (hullcap_video_io.so, capture/video_io/): opencv_videoio brings in FFmpeg, GStreamer and
// some hundred shared libraries that every hullcap process would otherwise load at start-up, and
// only import-video and export-video need them.
//
// The module is looked for at HULLCAP_VIDEO_MODULE when that is set (and only there), else where the
// install puts it relative to the executable (<libdir>/hullcap/ beside <bindir>), else, for a
// program of this build tree, in the build tree.
#pragma once

#include <opencv2/core/mat.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hullcap {

// A video file read forward, as cv::VideoCapture with the FFmpeg backend reads it.
class VideoFileReader {
 public:
  virtual ~VideoFileReader() = default;
  // False when FFmpeg cannot open the file; *why: the decoder's own words when it gave any, or "".
  virtual bool Open(const std::string& path, std::string* why) = 0;
  virtual int Width() const = 0;
  virtual int Height() const = 0;
  virtual double Fps() const = 0;         // as the container states it (0 or nonsense: unknown)
  virtual double FrameCount() const = 0;  // as the container declares it (0 or less: unknown)
  virtual double FourCc() const = 0;      // the codec's four characters packed as OpenCV does
  // Advances to the next frame; false at the end of the stream or when it fails.
  virtual bool Grab() = 0;
  virtual double PositionMs() const = 0;  // the grabbed frame's timestamp (negative: none)
  // Decodes the grabbed frame; false when it cannot be decoded.
  virtual bool Retrieve(cv::Mat* frame) = 0;
};

// A video file written frame by frame, as cv::VideoWriter with the FFmpeg backend writes it.
class VideoFileWriter {
 public:
  virtual ~VideoFileWriter() = default;
  // False when this FFmpeg cannot write `fourcc` (four characters, e.g. "avc1") to `path`.
  virtual bool Open(const std::string& path, const std::string& fourcc, double fps, cv::Size size) = 0;
  virtual void Write(const cv::Mat& bgr) = 0;  // 8-bit BGR of the opened size
  virtual void Close() = 0;                    // finishes the file
};

// A reader or writer of the video module. Throws InputError, a sentence naming the paths tried, why
// the module did not load and what to do, when it cannot be loaded.
std::unique_ptr<VideoFileReader> NewVideoFileReader();
std::unique_ptr<VideoFileWriter> NewVideoFileWriter();

// The interface between the loader (capture/video_file.cpp) and the module: the module exports
// `extern "C" const VideoModuleEntry* hullcap_video_io_entry(int version)`, which answers null for a
// version other than its own. Loader and module are built together (same compiler and libstdc++),
// so C++ objects pass through these fixed signatures.
constexpr int kVideoModuleVersion = 1;
struct VideoModuleEntry {
  int version;
  VideoFileReader* (*new_reader)();
  VideoFileWriter* (*new_writer)();
};
using VideoModuleEntryFunction = const VideoModuleEntry* (*)(int version);
constexpr const char* kVideoModuleEntrySymbol = "hullcap_video_io_entry";

}  // namespace hullcap
