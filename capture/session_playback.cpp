#include "capture/session_playback.h"

#include "common/input_error.h"

#include <atomic>
#include <cstdio>

namespace hullcap::capture {

SessionPlayback PlaySession(const std::string& session_dir) {
  auto session = std::make_shared<const Session>(Session::Open(session_dir));
  if (session->info().frame_count <= 0) throw InputError("session '" + session_dir + "' has no frames to play");
  SessionPlayback p;
  p.session = session;
  p.first_frame = session->first_frame();
  p.frame_count = session->info().frame_count;
  p.studio.prepared_frames = p.frame_count;
  auto warned = std::make_shared<std::atomic<bool>>(false);
  p.studio.provider = [session, warned](int camera, std::uint64_t seq, cv::Mat& out) {
    const int frame = session->first_frame() + int(seq % std::uint64_t(session->info().frame_count));
    std::string error;
    out = session->ReadFrame(camera, frame, &error);
    if (out.empty()) {
      const Camera& c = session->rig().cameras.at(std::size_t(camera));
      out = cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar(0, 0, 0));
      if (!warned->exchange(true)) std::fprintf(stderr, "playback: %s; showing black\n", error.c_str());
    }
  };
  return p;
}

}  // namespace hullcap::capture
