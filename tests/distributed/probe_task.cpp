#include "tests/distributed/probe_task.h"

#include "common/atomic_file.h"
#include "rigs/ring_rig.h"
#include "common/fingerprint.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <vector>

namespace hullcap::distributed::testing {

namespace fs = std::filesystem;
using nlohmann::json;

void WriteProbeSession(const std::string& dir, const ProbeSessionOptions& o) {
  RingRigOptions ro;
  ro.width = o.width;
  ro.height = o.height;
  ro.ring_heights = {1.0};
  ro.cameras_per_ring = o.cameras;
  const Rig rig = MakeRingRig(ro);
  SessionInfo info;
  info.kind = SessionKind::kPerformance;
  info.frame_count = o.frames;
  info.first_frame = o.first_frame;
  SessionWriter w(dir, info, rig);
  for (int f = o.first_frame; f < o.first_frame + o.frames; ++f)
    for (int c = 0; c < o.cameras; ++c) {
      cv::Mat img(o.height, o.width, CV_8UC3);
      for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x)
          img.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar((x * 7 + f * 13 + c * 31) & 255), uchar((y * 5 + f * 3) & 255),
                                              uchar(((x ^ y) + f * c) & 255));
      w.WriteFrame(c, f, img);
    }
  w.Finish();
}

std::uint64_t ProbeChecksum(const Session& session, int frame, int rounds, std::string* result_bytes) {
  std::uint64_t sum = 0;
  for (int c = 0; c < session.rig().CameraCount(); ++c) {
    std::string error;
    const cv::Mat img = session.ReadFrame(c, frame, &error);
    if (img.empty()) throw std::runtime_error(error);
    const int w = img.cols * 3, h = img.rows;
    std::vector<std::uint32_t> a(std::size_t(w) * h), b(a.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) a[std::size_t(y) * w + x] = img.ptr<uchar>(y)[x];
    for (int r = 0; r < rounds; ++r) {  // integer 3x3 smoothing with wrap-around, exact everywhere
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          std::uint32_t s = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -3; dx <= 3; dx += 3) s += a[std::size_t((y + dy + h) % h) * w + (x + dx + w) % w];
          b[std::size_t(y) * w + x] = (s * 7 + std::uint32_t(r)) % 65521u;
        }
      a.swap(b);
    }
    for (std::uint32_t v : a) sum = sum * 1099511628211ull + v;
    if (result_bytes) result_bytes->append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(std::uint32_t));
  }
  return sum;
}

FrameTask MakeProbeTask(std::shared_ptr<const Session> session, const ProbeOptions& o) {
  const std::string out_dir = session->dir() + "/" + o.out_subdir;
  FrameTask task;
  task.stage = "probe";
  task.base_dir = session->dir();
  task.ledger_dir = out_dir + "/frame_records";
  task.output_dirs = {out_dir};
  task.fingerprint = [session, o](int frame) {
    Fingerprint fp(session->dir());
    fp.Add("work_rounds", o.work_rounds);
    for (int c = 0; c < session->rig().CameraCount(); ++c) fp.AddFile(session->FramePath(c, frame));
    return fp.Digest();
  };
  task.run = [session, o, out_dir](int frame) {
    if (o.fail_frames.count(frame)) throw std::runtime_error("a deliberate failure");
    if (o.sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(o.sleep_ms));
    std::string bytes;
    const std::uint64_t sum = ProbeChecksum(*session, frame, o.work_rounds, &bytes);
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.bin", frame);
    WriteFileAtomically(out_dir + name, bytes);
    FrameOutcome out;
    out.outputs = {out_dir + name};
    out.record_json = json{{"frame", frame}, {"checksum", HexDigest(sum)}, {"bytes", bytes.size()}}.dump();
    if (o.flag_frames.count(frame)) {
      out.status = FrameStatus::kFlagged;
      out.message = "frame " + std::to_string(frame) + " is flagged on purpose";
    }
    return out;
  };
  task.finish = [out_dir](const std::vector<FrameRecord>& records) {
    json frames = json::array();
    for (const FrameRecord& r : records)
      frames.push_back({{"frame", r.frame}, {"status", ToString(r.status)},
                        {"record", r.record_json.empty() ? json() : json::parse(r.record_json)}});
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    WriteFileAtomically(out_dir + "/probe.json", json{{"frames", frames}}.dump(1) + "\n");
  };
  return task;
}

}  // namespace hullcap::distributed::testing
