#include "icp/track_stage.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "skeleton/template_io.h"

#include <nlohmann/json.hpp>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>

namespace hullcap {

namespace {
namespace fs = std::filesystem;

std::string Relative(const std::string& path, const std::string& base) {
  std::error_code ec;
  const fs::path rel = fs::relative(path, base, ec);
  if (ec || rel.empty() || rel.string().rfind("..", 0) == 0) return path;
  return rel.string();
}

// The carve summary's frames whose hull reaches faces of the capture volume. The summary is the
// carver's report, not an input the fit needs: when it is missing or unreadable there is nothing to add.
std::map<int, std::vector<std::string>> ReadCutFaces(const std::string& hull_dir) {
  std::map<int, std::vector<std::string>> cut;
  std::ifstream in(fs::path(hull_dir) / "carve.json");
  if (!in) return cut;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("frames") || !j["frames"].is_array()) return cut;
  for (const nlohmann::json& f : j["frames"]) {
    if (!f.is_object() || !f.contains("frame") || !f["frame"].is_number_integer() || !f.contains("touched_faces") ||
        !f["touched_faces"].is_array())
      continue;
    std::vector<std::string> faces;
    for (const nlohmann::json& face : f["touched_faces"])
      if (face.is_string()) faces.push_back(face.get<std::string>());
    if (!faces.empty()) cut[f["frame"].get<int>()] = std::move(faces);
  }
  return cut;
}

// "+y side" / "-x and +y sides"
std::string SidesText(const std::vector<std::string>& faces) {
  std::string s;
  for (std::size_t i = 0; i < faces.size(); ++i)
    s += (i == 0 ? "" : i + 1 == faces.size() ? " and " : ", ") + faces[i];
  return s + (faces.size() == 1 ? " side" : " sides");
}

// The session's tallies from its frames.
void CountStatuses(TrackSessionResult* r) {
  for (const TrackedFrame& t : r->frames) {
    r->ok += t.fit.status == FitStatus::kOk;
    r->poor += t.fit.status == FitStatus::kPoor;
    r->failed += t.fit.status == FitStatus::kFailed;
    r->missing_hulls += t.hull.empty();
  }
}
}  // namespace

TrackStage::TrackStage(std::shared_ptr<const Session> session, const std::string& template_path,
                       const TrackOptions& options, StageIo io)
    : session_(std::move(session)), template_path_(template_path), options_(options), io_(io),
      created_(std::chrono::steady_clock::now()) {
  if (const std::string problem = options.Check(); !problem.empty()) throw InputError("track options: " + problem);
  const std::string dir = session_->dir();
  body_ = std::make_shared<const BodyTemplate>(LoadTemplate(template_path));
  model_ = std::make_shared<const IcpModel>(IcpModel::Prepare(*body_, options.model));
  const int first = options.first_frame < 0 ? session_->first_frame() : options.first_frame;
  if (first < session_->first_frame() || first >= session_->end_frame())
    throw InputError("track: first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session_->first_frame()) + ".." + std::to_string(session_->end_frame() - 1) + ".");
  const int end =
      options.frame_count < 0 ? session_->end_frame() : std::min(session_->end_frame(), first + options.frame_count);
  for (int f = first; f < end; ++f) frames_.push_back(f);
  out_dir_ = TrackOutDir(dir, options);
  hull_dir_ = TrackHullDir(dir, options);
  options_json_ = TrackOptionsToJson(options);
  if (io_ == StageIo::kFiles) cut_faces_ = ReadCutFaces(hull_dir_);
}

std::string TrackStage::base_dir() const { return session_->dir(); }
std::string TrackStage::records_dir() const { return FrameRecordsDir(out_dir_); }

FrameInputs TrackStage::Inputs(int frame) const {
  const HullFiles hulls(hull_dir_);
  FrameInputs in;
  in.Value("options", options_json_);
  in.File(template_path_);
  in.File(hulls.Surface(frame));
  in.File(hulls.Occupancy(frame));
  return in;
}

HullSurfaceFrame TrackStage::ReadHull(int frame) const {
  HullSurfaceFrame h;
  h.frame = frame;
  std::string file;
  if (LoadHullSurface(hull_dir_, frame, &h.points, &h.normals, &file, &h.problem)) h.source = Relative(file, session_->dir());
  if (const auto it = cut_faces_.find(frame); it != cut_faces_.end()) h.cut_faces = it->second;
  return h;
}

TrackedFrame TrackStage::Track(const HullSurfaceFrame& hull, const BodyPose* start, FitWorkspace* workspace) const {
  TrackedFrame t;
  t.frame = hull.frame;
  const KinematicModel& km = model_->kinematics();
  if (hull.problem.empty()) {
    t.hull = hull.source;
    t.fit = FitFrame(*model_, hull.points, hull.normals, options_.fit, start, workspace);
    // The operator's first question about a poor frame: was the performer in the volume?
    if (t.fit.status != FitStatus::kOk && !hull.cut_faces.empty())
      t.fit.reason += std::string(t.fit.reason.empty() ? "" : "; ") + "the hull reaches the capture volume's " +
                      SidesText(hull.cut_faces) + ", so the performer was probably partly outside the volume";
  } else {
    t.fit.status = FitStatus::kFailed;
    t.fit.reason = hull.problem;
    t.fit.pose = NeutralPose(km);
    t.fit.segments.resize(km.JointCount());
  }
  return t;
}

std::string TrackStage::WritePose(const TrackedFrame& frame) const {
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  const std::string path = TrackingFiles(out_dir_).Frame(frame.frame);
  SaveTrackedFrame(model_->kinematics(), frame, path);
  return path;
}

FrameOutcome TrackStage::Run(int frame) const {
  if (io_ != StageIo::kFiles) throw InputError("the track stage was built for frames in memory; it writes no files");
  if (options_.from_previous)
    throw InputError("track: --from-previous starts each frame from the previous frame's pose, so its frames cannot "
                     "be computed independently; it runs in one process without the frame runner.");
  return RunOn(ReadHull(frame));
}

FrameOutcome TrackStage::RunOn(const HullSurfaceFrame& hull) const {
  if (io_ != StageIo::kFiles) throw InputError("the track stage was built for frames in memory; it writes no files");
  const TrackedFrame t = Track(hull, nullptr, &workspaces_.local());
  FrameOutcome outcome;
  outcome.outputs = {OutputPath(session_->dir(), WritePose(t))};
  outcome.record_json = TrackedFrameRecordJson(t);
  if (t.fit.status != FitStatus::kOk) {
    outcome.status = FrameStatus::kFlagged;
    outcome.message = "track frame " + std::to_string(hull.frame) + " " + ToString(t.fit.status) + ": " + t.fit.reason;
  }
  return outcome;
}

void TrackStage::WriteSummary(const std::vector<TrackedFrame>& frames, double seconds) const {
  WriteTrackSummary(model_->kinematics(), frames, session_->dir(), template_path_, body_->provenance,
                    session_->info().fps, options_, seconds);
}

void TrackStage::Finish(const std::vector<FrameRecord>& records) {
  result_ = TrackSessionResult();
  result_.out_dir = out_dir_;
  for (const FrameRecord& r : records) {
    if (r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged) {
      result_.frames.push_back(TrackedFrameFromRecord(r.record_json, "track frame " + std::to_string(r.frame)));
      continue;
    }
    TrackedFrame t;  // not finished in this run: failed, with the reason, as a missing hull is reported
    t.frame = r.frame;
    t.fit.status = FitStatus::kFailed;
    t.fit.reason = "frame " + std::to_string(r.frame) + " was not tracked (" +
                   (r.message.empty() ? std::string("the run stopped") : r.message) + "); run the command again";
    t.fit.pose = NeutralPose(model_->kinematics());
    result_.frames.push_back(std::move(t));
  }
  CountStatuses(&result_);
  result_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - created_).count();
  WriteSummary(result_.frames, result_.seconds);
}

TrackSessionResult TrackStage::TrackAll(const std::function<void(int, int)>& progress) const {
  const std::vector<int>& frames = frames_;
  const int n = int(frames.size());
  TrackSessionResult result;
  result.out_dir = out_dir_;
  std::error_code ec;
  fs::create_directories(result.out_dir, ec);
  if (ec) throw InputError("track: cannot create " + result.out_dir + " (" + ec.message() + ").");
  WriteFileAtomically(TrackingFiles(result.out_dir).Options(), options_json_);
  result.frames.resize(std::size_t(n));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto report = [&] {
    const int d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(d, n);
    }
  };
  tbb::enumerable_thread_specific<FitWorkspace> workspaces;  // one per thread that fits frames
  auto track = [&](int i, const BodyPose* start) {
    result.frames[std::size_t(i)] = Track(ReadHull(frames[std::size_t(i)]), start, &workspaces.local());
    WritePose(result.frames[std::size_t(i)]);
    report();
  };
  if (options_.from_previous) {
    for (int i = 0; i < n; ++i) {
      const TrackedFrame* prev = i > 0 ? &result.frames[std::size_t(i - 1)] : nullptr;
      track(i, prev && prev->fit.status == FitStatus::kOk ? &prev->fit.pose : nullptr);
    }
  } else {
    tbb::parallel_for(0, n, [&](int i) { track(i, nullptr); });
  }
  CountStatuses(&result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - created_).count();
  WriteSummary(result.frames, result.seconds);
  return result;
}

}  // namespace hullcap
