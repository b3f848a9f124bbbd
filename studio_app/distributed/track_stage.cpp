#include "studio_app/distributed/track_stage.h"

#include "common/input_error.h"
#include "common/json_integer.h"
#include "skeleton/template_io.h"
#include "studio_app/distributed/fingerprint.h"

#include <nlohmann/json.hpp>
#include <tbb/enumerable_thread_specific.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace hullcap::distributed {

namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

std::string Index6(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

FitStatus ParseFitStatus(const std::string& text, const std::string& source) {
  for (FitStatus s : {FitStatus::kOk, FitStatus::kPoor, FitStatus::kFailed})
    if (text == ToString(s)) return s;
  throw InputError(source + ": unknown fit status '" + text + "'");
}
}  // namespace

// Doubles are printed as the shortest text that reads back to the same value, so the record is exact.
std::string TrackedFrameRecordJson(const TrackedFrame& t) {
  const FrameFit& f = t.fit;
  json j;
  j["frame"] = t.frame;
  j["hull"] = t.hull;
  j["status"] = ToString(f.status);
  j["reason"] = f.reason;
  j["inlier_ratio"] = f.inlier_ratio;
  j["residual_rms"] = f.residual_rms;
  j["data_explained"] = f.data_explained;
  j["root_candidates"] = f.root_candidates;
  j["hypotheses"] = f.hypotheses;
  j["recovered"] = f.recovered;
  j["from_start_pose"] = f.from_start_pose;
  const Eigen::Vector3d& r = f.pose.root_position;
  j["root_position"] = {r.x(), r.y(), r.z()};
  json angles = json::array();
  for (const Eigen::Vector3d& a : f.pose.angles) angles.push_back({a[0], a[1], a[2]});
  j["angles"] = angles;
  json world = json::array();
  for (const Eigen::Isometry3d& w : f.world_from_joint) {
    json m = json::array();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col) m.push_back(w.matrix()(row, col));
    world.push_back(m);
  }
  j["world_from_joint"] = world;
  return j.dump();
}

TrackedFrame TrackedFrameFromRecord(const std::string& json_text, const std::string& source) {
  TrackedFrame t;
  try {
    const json j = json::parse(json_text);
    t.frame = JsonInteger<int>(j.at("frame"), source + ": field 'frame'");
    t.hull = j.at("hull").get<std::string>();
    FrameFit& f = t.fit;
    f.status = ParseFitStatus(j.at("status").get<std::string>(), source);
    f.reason = j.at("reason").get<std::string>();
    f.inlier_ratio = j.at("inlier_ratio").get<double>();
    f.residual_rms = j.at("residual_rms").get<double>();
    f.data_explained = j.at("data_explained").get<double>();
    f.root_candidates = JsonInteger<int>(j.at("root_candidates"), source + ": field 'root_candidates'");
    f.hypotheses = JsonInteger<int>(j.at("hypotheses"), source + ": field 'hypotheses'");
    f.recovered = j.at("recovered").get<bool>();
    f.from_start_pose = j.at("from_start_pose").get<bool>();
    const json& r = j.at("root_position");
    f.pose.root_position = {r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>()};
    for (const json& a : j.at("angles")) f.pose.angles.emplace_back(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
    for (const json& m : j.at("world_from_joint")) {
      Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 4; ++col) w.matrix()(row, col) = m.at(std::size_t(4 * row + col)).get<double>();
      f.world_from_joint.push_back(w);
    }
  } catch (const json::exception& e) {
    throw InputError(source + ": not a tracked frame record (" + e.what() + ")");
  }
  return t;
}

TrackStage MakeTrackStage(std::shared_ptr<const Session> session, const std::string& template_path,
                          const TrackOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string problem = options.Check(); !problem.empty()) throw InputError("track options: " + problem);
  if (options.from_previous)
    throw InputError("track: --from-previous starts each frame from the previous frame's pose, so its frames cannot "
                     "be computed independently; it runs in one process without the frame runner.");
  const std::string dir = session->dir();
  auto body = std::make_shared<const BodyTemplate>(LoadTemplate(template_path));
  auto model = std::make_shared<const IcpModel>(IcpModel::Prepare(*body, options.model));
  const int first = options.first_frame < 0 ? session->first_frame() : options.first_frame;
  if (first < session->first_frame() || first >= session->end_frame())
    throw InputError("track: first frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session->first_frame()) + ".." + std::to_string(session->end_frame() - 1) + ".");
  const int end = options.frame_count < 0 ? session->end_frame() : std::min(session->end_frame(), first + options.frame_count);
  const std::string out = TrackOutDir(dir, options);
  const std::string hulls = TrackHullDir(dir, options);
  const std::string options_json = TrackOptionsToJson(options);

  TrackStage stage;
  for (int f = first; f < end; ++f) stage.frames.push_back(f);
  FrameTask& task = stage.task;
  task.stage = "track";
  task.base_dir = dir;
  task.ledger_dir = out + "/frame_records";
  task.output_dirs = {out};
  task.fingerprint = [dir, hulls, options_json, template_path](int frame) {
    Fingerprint fp(dir);
    fp.Add("options", options_json);
    fp.AddFile(template_path);
    fp.AddFile(hulls + "/" + Index6(frame) + "_surface.ply");
    fp.AddFile(hulls + "/" + Index6(frame) + ".occ");
    return fp.Digest();
  };
  task.concurrent_frames = true;  // FitFrame is single-threaded and pure; frames are independent
  // One fit workspace per thread that runs frames (its buffers reused from frame to frame).
  auto workspaces = std::make_shared<tbb::enumerable_thread_specific<FitWorkspace>>();
  task.run = [model, dir, out, options, workspaces](int frame) {
    const TrackedFrame t = TrackFrame(*model, dir, frame, options, nullptr, &workspaces->local());
    FrameOutcome outcome;
    outcome.record_json = TrackedFrameRecordJson(t);
    outcome.outputs = {OutputPath(dir, out + "/" + Index6(frame) + ".json")};
    if (t.fit.status != FitStatus::kOk) {
      outcome.status = FrameStatus::kFlagged;
      outcome.message = "track frame " + std::to_string(frame) + " " + ToString(t.fit.status) + ": " + t.fit.reason;
    }
    return outcome;
  };
  auto result = stage.result;
  task.finish = [session, body, model, dir, out, options, template_path, result, t0](const std::vector<FrameRecord>& records) {
    *result = TrackSessionResult();
    result->out_dir = out;
    for (const FrameRecord& r : records) {
      if (r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged) {
        result->frames.push_back(TrackedFrameFromRecord(r.record_json, "track frame " + std::to_string(r.frame)));
        continue;
      }
      TrackedFrame t;  // not finished in this run: failed, with the reason, as TrackFrame reports a missing hull
      t.frame = r.frame;
      t.fit.status = FitStatus::kFailed;
      t.fit.reason = "frame " + std::to_string(r.frame) + " was not tracked (" +
                     (r.message.empty() ? std::string("the run stopped") : r.message) + "); run the command again";
      t.fit.pose = NeutralPose(model->kinematics());
      result->frames.push_back(std::move(t));
    }
    for (const TrackedFrame& t : result->frames) {
      result->ok += t.fit.status == FitStatus::kOk;
      result->poor += t.fit.status == FitStatus::kPoor;
      result->failed += t.fit.status == FitStatus::kFailed;
      result->missing_hulls += t.hull.empty();
    }
    result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WriteTrackSummary(model->kinematics(), result->frames, dir, template_path, body->provenance, session->info().fps,
                      options, result->seconds);
  };
  return stage;
}

}  // namespace hullcap::distributed
