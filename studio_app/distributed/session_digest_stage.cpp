#include "studio_app/distributed/session_digest_stage.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session_layout.h"
#include "common/fingerprint.h"
#include "studio_app/distributed/frame_ledger.h"
#include "studio_app/distributed/stage_task.h"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdio>
#include <filesystem>

namespace hullcap::distributed {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
std::uint64_t PixelHash(const cv::Mat& image) {
  std::uint64_t h = HashBytes(&image.rows, sizeof image.rows, std::uint64_t(image.cols));
  for (int y = 0; y < image.rows; ++y) h = HashBytes(image.ptr(y), image.cols * image.elemSize(), h);
  return h;
}
}  // namespace

std::string DigestOptions::Check() const { return ""; }

std::vector<int> SessionFrames(const Session& session) {
  std::vector<int> frames;
  for (int f = session.first_frame(); f < session.end_frame(); ++f) frames.push_back(f);
  return frames;
}

SessionDigestStage::SessionDigestStage(std::shared_ptr<const Session> session, const DigestOptions& options)
    : session_(std::move(session)) {
  if (const std::string why = options.Check(); !why.empty()) throw InputError("digest options: " + why);
  out_dir_ = options.out_dir.empty() ? session_->dir() + "/digest" : options.out_dir;
  frames_ = SessionFrames(*session_);
}

std::string SessionDigestStage::base_dir() const { return session_->dir(); }
std::string SessionDigestStage::records_dir() const { return FrameRecordsDir(out_dir_); }

FrameInputs SessionDigestStage::Inputs(int frame) const {
  FrameInputs in;
  in.Value("stage", "digest/1");
  for (int c = 0; c < session_->rig().CameraCount(); ++c) in.File(session_->FramePath(c, frame));
  return in;
}

FrameOutcome SessionDigestStage::Run(int frame) const {
  FrameOutcome out;
  json cameras = json::array();
  std::vector<std::string> problems;
  for (int c = 0; c < session_->rig().CameraCount(); ++c) {
    std::string error;
    const cv::Mat img = session_->ReadFrame(c, frame, &error);
    json cam{{"camera", session_->rig().cameras[std::size_t(c)].name}};
    if (img.empty()) {
      cam["status"] = "bad";
      cam["problem"] = error;
      problems.push_back(error);
    } else {
      const cv::Scalar m = cv::mean(img);
      cam["status"] = "ok";
      cam["pixels"] = HexDigest(PixelHash(img));
      cam["mean_bgr"] = {m[0], m[1], m[2]};
    }
    cameras.push_back(std::move(cam));
  }
  json rec{{"frame", frame}, {"cameras", std::move(cameras)}};
  if (!problems.empty()) {
    out.status = FrameStatus::kFlagged;
    out.message = "frame " + std::to_string(frame) + ": " + problems.front() +
                  (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more)" : "");
  }
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  const std::string path = out_dir_ + "/" + FrameName(frame) + ".json";
  WriteFileAtomically(path, rec.dump(1) + "\n");
  out.outputs.push_back(path);
  out.record_json = rec.dump();
  return out;
}

void SessionDigestStage::Finish(const std::vector<FrameRecord>& records) {
  json frames = json::array(), flagged = json::array(), missing = json::array();
  for (const FrameRecord& r : records) {
    if (r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged) {
      frames.push_back(json::parse(r.record_json));
      if (r.status == FrameStatus::kFlagged) flagged.push_back({{"frame", r.frame}, {"problem", r.message}});
    } else {
      missing.push_back({{"frame", r.frame}, {"status", ToString(r.status)}, {"problem", r.message}});
    }
  }
  json j{{"format", "hullcap-digest/1"}, {"frames", std::move(frames)}, {"flagged", std::move(flagged)},
         {"not_done", std::move(missing)}};
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  WriteFileAtomically(out_dir_ + "/digest.json", j.dump(1) + "\n");
  WriteFileAtomically(out_dir_ + "/digest_options.json", json{{"out_dir", out_dir_}}.dump(1) + "\n");
}

FrameTask MakeDigestTask(std::shared_ptr<const Session> session, const DigestOptions& options) {
  return StageTask(std::make_shared<SessionDigestStage>(std::move(session), options));
}

}  // namespace hullcap::distributed
