#include "rigs/calibration/board_observations.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <mutex>

namespace hullcap {

int BoardObservations::ViewCount(int camera) const {
  int n = 0;
  for (const BoardDetection& d : views[camera]) n += d.size() > 0;
  return n;
}

int BoardObservations::CornerCount(int camera) const {
  int n = 0;
  for (const BoardDetection& d : views[camera]) n += d.size();
  return n;
}

BoardObservations DetectBoards(const Session& session, const CalibrationBoard& board,
                               const BoardDetectionOptions& options, const std::function<void(int, int)>& progress) {
  const BoardDetector detector(board, options);
  const int cameras = session.rig().CameraCount();
  const int frames = session.info().frame_count;
  BoardObservations obs;
  obs.first_frame = session.first_frame();
  obs.views.assign(cameras, std::vector<BoardDetection>(frames));
  std::vector<std::string> issues(std::size_t(cameras) * frames);
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  const int total = cameras * frames;
  tbb::parallel_for(0, total, [&](int job) {
    const int c = job / frames, k = job % frames;
    std::string error;
    const cv::Mat image = session.ReadFrame(c, obs.first_frame + k, &error);
    if (image.empty()) issues[job] = error;
    else obs.views[c][k] = detector.Detect(image);
    const int n = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(n, total);
    }
  });
  for (std::string& s : issues)
    if (!s.empty()) obs.issues.push_back(std::move(s));
  return obs;
}

}  // namespace hullcap
