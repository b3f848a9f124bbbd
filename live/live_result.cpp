#include "live/live_result.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace hullcap::live {

MsFigures Summarise(std::vector<double> ms) {
  MsFigures f;
  if (ms.empty()) return f;
  std::sort(ms.begin(), ms.end());
  const auto rank = [&](double p) {
    const std::size_t k = std::size_t(std::ceil(p * double(ms.size())));
    return ms[std::min(ms.size() - 1, k == 0 ? 0 : k - 1)];
  };
  f.count = int(ms.size());
  f.mean = std::accumulate(ms.begin(), ms.end(), 0.0) / double(ms.size());
  f.p50 = rank(0.50);
  f.p95 = rank(0.95);
  f.max = ms.back();
  return f;
}

namespace {
nlohmann::json Json(const MsFigures& f) {
  return {{"count", f.count}, {"mean", f.mean}, {"p50", f.p50}, {"p95", f.p95}, {"max", f.max}};
}
}  // namespace

std::string LiveResult::ToJson() const {
  nlohmann::json j;
  j["frames_in"] = frames_in;
  j["frames_processed"] = frames_processed;
  j["frames_dropped"] = frames_dropped;
  j["frames_flagged"] = frames_flagged;
  j["fps"] = fps;
  j["latency_ms"] = Json(latency_ms);
  j["stage_ms"] = {{"key", Json(key_ms)}, {"carve", Json(carve_ms)}, {"track", Json(track_ms)}};
  j["duration_s"] = duration_s;
  j["cameras"] = cameras;
  j["width"] = width;
  j["height"] = height;
  j["voxel_size"] = voxel_size;
  return j.dump(2) + "\n";
}

std::string LiveResult::Summary() const {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "%d framesets in, %d processed (%d flagged), %d dropped in %.1f s: %.1f fps\n"
                "latency capture -> pose: p50 %.0f ms, p95 %.0f ms, max %.0f ms\n"
                "per frame: key %.0f ms (p95 %.0f), carve %.0f ms (p95 %.0f), track %.0f ms (p95 %.0f)\n"
                "%d cameras %dx%d, %.1f cm voxels",
                frames_in, frames_processed, frames_flagged, frames_dropped, duration_s, fps, latency_ms.p50,
                latency_ms.p95, latency_ms.max, key_ms.mean, key_ms.p95, carve_ms.mean, carve_ms.p95, track_ms.mean,
                track_ms.p95, cameras, width, height, voxel_size * 100);
  return buf;
}

}  // namespace hullcap::live
