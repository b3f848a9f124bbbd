#include "capture/keying/key_stage.h"

#include "common/fingerprint.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "session/silhouette_flags.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <mutex>

namespace hullcap::keying {

namespace {
// What every frame's result depends on besides its own images: the options, and per camera the model
// as built (mode, settings after tuning, its clean-plate files).
std::string PlanDigest(const Session& session, const KeySessionPlan& plan) {
  Fingerprint fp(session.dir());
  fp.Add("options", plan.options.ToJson());
  for (std::size_t i = 0; i < plan.cameras.size(); ++i) {
    const KeyerModel& m = plan.builds[i].model;
    fp.Add("camera", m.camera());
    fp.Add("mode", ToString(m.mode()));
    fp.Add("settings", m.options().ToJson());
    const int plates = session.CleanPlateCount(plan.cameras[i]);
    fp.Add("plates", plates);
    for (int k = 0; k < plates; ++k) fp.AddFile(session.CleanPlatePath(plan.cameras[i], k));
  }
  return fp.Digest();
}
}  // namespace

KeyStage::KeyStage(std::shared_ptr<const Session> session, const KeySessionOptions& options,
                   const CameraModelProvider& models, std::function<void(const std::string&)> warning, StageIo io)
    : session_(std::move(session)), io_(io), warning_(std::move(warning)) {
  plan_ = std::make_shared<const KeySessionPlan>(PlanKeySession(*session_, options, models, io == StageIo::kFiles));
  frames_ = plan_->Frames();
  plan_digest_ = PlanDigest(*session_, *plan_);
}

std::string KeyStage::base_dir() const { return session_->dir(); }
std::string KeyStage::records_dir() const { return FrameRecordsDir(plan_->out_dir); }

std::vector<std::string> KeyStage::output_dirs() const {
  const SessionLayout layout(session_->dir());
  std::vector<std::string> dirs;
  for (const auto& b : plan_->builds) {
    dirs.push_back(layout.SilhouetteDir(b.model.camera()));
    dirs.push_back(layout.PreviewDir(b.model.camera()));
  }
  return dirs;
}

FrameInputs KeyStage::Inputs(int frame) const {
  const SessionLayout layout(session_->dir());
  FrameInputs in;
  in.Value("plan", plan_digest_);
  in.Value("preview", plan_->IsPreviewFrame(frame) ? 1 : 0);
  for (std::size_t i = 0; i < plan_->cameras.size(); ++i) {
    in.File(session_->FramePath(plan_->cameras[i], frame));
    if (plan_->evaluate) in.File(layout.TruthSilhouettePath(plan_->builds[i].model.camera(), frame));
  }
  return in;
}

FrameOutcome KeyStage::Run(int frame) const { return RunFrame(frame, nullptr); }

FrameOutcome KeyStage::RunFrame(int frame, KeyedFrameset* kept) const {
  if (io_ != StageIo::kFiles) throw InputError("the key stage was built for frames in memory; it writes no files");
  std::vector<cv::Mat> masks;
  KeySessionFrameResult r = KeySessionFrame(*session_, *plan_, frame, warning_, nullptr, kept ? &masks : nullptr);
  FrameOutcome out;
  out.record_json = r.ToJson();
  for (const std::string& f : r.files) out.outputs.push_back(OutputPath(session_->dir(), f));
  std::string why;
  for (const KeyedCameraFrame& c : r.cameras)
    if (!c.record.usable()) why += (why.empty() ? "" : "; ") + c.record.warning;
  if (!why.empty()) {
    out.status = FrameStatus::kFlagged;
    out.message = "key frame " + std::to_string(frame) + ": " + why;
  }
  if (kept) {
    kept->result = std::move(r);
    kept->masks = std::move(masks);
  }
  return out;
}

Frameset KeyStage::ReadFrameset(int frame) const {
  Frameset fs;
  fs.frame = frame;
  fs.cameras.resize(session_->rig().cameras.size());
  tbb::parallel_for(std::size_t(0), plan_->cameras.size(), [&](std::size_t i) {
    const int c = plan_->cameras[i];
    fs.cameras[std::size_t(c)] = ReadCameraImage(*session_, c, frame);
  });
  return fs;
}

KeyedFrameset KeyStage::Key(const Frameset& frameset) const {
  if (frameset.cameras.size() != session_->rig().cameras.size())
    throw InputError("key frame " + std::to_string(frameset.frame) + ": a frameset of " +
                     std::to_string(frameset.cameras.size()) + " cameras for a rig of " +
                     std::to_string(session_->rig().cameras.size()));
  const std::size_t n = plan_->cameras.size();
  KeyedFrameset out;
  out.result.frame = frameset.frame;
  out.result.cameras.resize(n);
  out.masks.resize(n);
  std::vector<double> seconds(n, 0.0);
  std::mutex mu;
  const auto warn = [&](const std::string& s) {
    if (!warning_) return;
    std::lock_guard<std::mutex> lock(mu);
    warning_(s);
  };
  tbb::enumerable_thread_specific<KeyScratch> scratch;
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    out.result.cameras[i] = KeyCameraImage(*plan_, i, frameset.frame, frameset.cameras[std::size_t(plan_->cameras[i])],
                                           &scratch.local(), warn, &out.masks[i], &seconds[i]);
  });
  for (double s : seconds) out.result.keying_seconds += s;
  return out;
}

SilhouetteSet KeyStage::Silhouettes(const KeyedFrameset& keyed) const {
  const std::size_t n = session_->rig().cameras.size();
  SilhouetteSet s;
  s.frame = keyed.result.frame;
  s.masks.resize(n);
  s.unknown.assign(n, "missing");  // not keyed: as the carver finds no silhouette file
  for (std::size_t i = 0; i < plan_->cameras.size(); ++i) {
    const std::size_t c = std::size_t(plan_->cameras[i]);
    const KeyedFrameRecord& rec = keyed.result.cameras[i].record;
    s.unknown[c] = KeyerFlagReason(rec.flags, rec.warning);
    if (s.unknown[c].empty() && keyed.masks[i].empty()) s.unknown[c] = "missing";
    if (s.unknown[c].empty()) s.masks[c] = keyed.masks[i];
  }
  return s;
}

void KeyStage::Finish(const std::vector<FrameRecord>& records) {
  std::vector<KeySessionFrameResult> frames;
  for (const FrameRecord& r : records) {
    if (r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged) {
      frames.push_back(KeySessionFrameResult::FromJson(r.record_json, "key frame " + std::to_string(r.frame)));
      continue;
    }
    // Not keyed in this run (failed or stopped): listed as missing, so the carver leaves it out.
    KeySessionFrameResult missing;
    missing.frame = r.frame;
    for (const auto& b : plan_->builds) {
      KeyedCameraFrame c;
      c.record.frame = r.frame;
      c.record.flags = kFlagMissing;
      c.record.warning = "camera " + b.model.camera() + ", frame " + std::to_string(r.frame) +
                         ": not keyed (" + (r.message.empty() ? std::string("the run stopped") : r.message) +
                         "); run the command again";
      missing.cameras.push_back(c);
    }
    frames.push_back(std::move(missing));
  }
  result_ = FinishKeySession(*session_, *plan_, frames);
}

}  // namespace hullcap::keying
