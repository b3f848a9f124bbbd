// The simulated studio's frame source: what the in-process Aravis fake cameras show. capture/ knows
// nothing of the simulator; studio_app and the tests fill a FrameProvider with its renders (or with
// synthetic frames).
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <functional>
#include <string>

namespace hullcap::capture {

// Fills `out` with what `camera` (rig index) sees at frame `frame_seq` (0, 1, ... on the studio's
// trigger grid): either a BGR image (CV_8UC3), which the fake camera's sensor turns into its pixel
// format (capture::BgrToRaw), or raw sensor data already in the camera's pixel format (CV_8UC1 of
// the camera's size for Mono8/Bayer; CV_8UC3 in R, G, B order is not distinguishable, so RGB8
// sensors always take BGR). Must be thread-safe when prepared_frames > 0 (called in parallel).
using FrameProvider = std::function<void(int camera, std::uint64_t frame_seq, cv::Mat& out)>;

struct SimulatedStudioOptions {
  FrameProvider provider;
  // > 0: call the provider for frames 0 .. n-1 of every camera before streaming and loop over them
  // (frame k shows source frame k % n): the stream threads then only copy. 0: call the provider
  // live, in each camera's stream thread, for every frame (it must keep up with the frame rate).
  int prepared_frames = 0;
  std::function<void(int done, int total)> progress;  // while preparing, per frame of all cameras
  std::string Check() const;
};

}  // namespace hullcap::capture
