#include "studio_app/distributed/key_stage.h"

#include "capture/keying/camera_model_wire.h"
#include "capture/keying/key_frame.h"
#include "session/session.h"
#include "studio_app/distributed/fingerprint.h"
#include "studio_app/distributed/shared_work.h"

#include <tbb/parallel_for.h>

#include <filesystem>
#include <map>
#include <mutex>

namespace hullcap::distributed {

namespace {
namespace fs = std::filesystem;

// What every frame's result depends on besides its own images: the options, and per camera the model
// as built (mode, settings after tuning, its clean-plate files).
std::string PlanDigest(const Session& session, const keying::KeySessionPlan& plan) {
  Fingerprint fp(session.dir());
  fp.Add("options", plan.options.ToJson());
  for (std::size_t i = 0; i < plan.cameras.size(); ++i) {
    const keying::KeyerModel& m = plan.builds[i].model;
    fp.Add("camera", m.camera());
    fp.Add("mode", keying::ToString(m.mode()));
    fp.Add("settings", m.options().ToJson());
    const int plates = session.CleanPlateCount(plan.cameras[i]);
    fp.Add("plates", plates);
    for (int k = 0; k < plates; ++k) fp.AddFile(session.CleanPlatePath(plan.cameras[i], k));
  }
  return fp.Digest();
}

// The plan's models built once for the whole job: each rank builds its share of the cameras and
// every rank decodes the others' (KeyerModel::Build from the shared statistics, milliseconds).
keying::CameraModelProvider SharedModels(std::shared_ptr<const Session> session,
                                         const keying::KeySessionOptions& options, const RunOptions& run) {
  return [session, options, run](const std::vector<int>& cameras) {
    std::map<int, keying::CameraModelBuild> built_here;
    std::mutex mu;
    const std::vector<std::string> bytes = BuildOnceAndShare(
        int(cameras.size()),
        [&](const std::vector<int>& items) {
          std::vector<std::string> out(items.size());
          tbb::parallel_for(std::size_t(0), items.size(), [&](std::size_t k) {
            const int camera = cameras[std::size_t(items[k])];
            keying::CleanPlateStats stats;
            keying::CameraModelBuild b = keying::BuildCameraModel(*session, camera, options, &stats);
            out[k] = keying::EncodeCameraModel(camera, b, stats);
            std::lock_guard<std::mutex> lock(mu);
            built_here[items[k]] = std::move(b);
          });
          return out;
        },
        run);
    std::vector<keying::CameraModelBuild> builds(cameras.size());
    tbb::parallel_for(std::size_t(0), cameras.size(), [&](std::size_t i) {
      const auto it = built_here.find(int(i));
      if (it != built_here.end()) {
        builds[i] = it->second;
        return;
      }
      const std::string& name = session->rig().cameras.at(std::size_t(cameras[i])).name;
      builds[i] = keying::DecodeCameraModel(*session, cameras[i], bytes[i], "the keyer model of camera " + name +
                                                                                " received from another rank");
    });
    return builds;
  };
}
}  // namespace

KeyStage MakeKeyStage(std::shared_ptr<const Session> session, const keying::KeySessionOptions& options,
                      std::function<void(const std::string&)> warning, const RunOptions& run) {
  KeyStage stage;
  keying::CameraModelProvider models;
  if (UsesMpi(run)) models = SharedModels(session, options, run);
  auto plan = std::make_shared<const keying::KeySessionPlan>(keying::PlanKeySession(*session, options, models));
  stage.plan = plan;
  stage.frames = plan->Frames();
  const std::string dir = session->dir();
  const std::string plan_digest = PlanDigest(*session, *plan);
  FrameTask& task = stage.task;
  task.stage = "key";
  task.base_dir = dir;
  task.ledger_dir = plan->out_dir + "/frame_records";
  for (const auto& b : plan->builds) {
    task.output_dirs.push_back(plan->out_dir + "/" + b.model.camera());
    task.output_dirs.push_back(plan->out_dir + "/preview/" + b.model.camera());
  }
  task.fingerprint = [session, plan, dir, plan_digest](int frame) {
    Fingerprint fp(dir);
    fp.Add("plan", plan_digest);
    fp.Add("preview", plan->IsPreviewFrame(frame) ? 1 : 0);
    for (std::size_t i = 0; i < plan->cameras.size(); ++i) {
      fp.AddFile(session->FramePath(plan->cameras[i], frame));
      if (plan->evaluate) {
        char name[32];
        std::snprintf(name, sizeof name, "/%06d.png", frame);
        fp.AddFile(plan->truth_dir + "/" + plan->builds[i].model.camera() + name);
      }
    }
    return fp.Digest();
  };
  task.run = [session, plan, warning](int frame) {
    const keying::KeySessionFrameResult r = keying::KeySessionFrame(*session, *plan, frame, warning);
    FrameOutcome out;
    out.record_json = r.ToJson();
    for (const std::string& f : r.files) out.outputs.push_back(OutputPath(session->dir(), f));
    std::string why;
    for (const keying::KeyedCameraFrame& c : r.cameras)
      if (!c.record.usable()) why += (why.empty() ? "" : "; ") + c.record.warning;
    if (!why.empty()) {
      out.status = FrameStatus::kFlagged;
      out.message = "key frame " + std::to_string(frame) + ": " + why;
    }
    return out;
  };
  auto result = stage.result;
  task.finish = [session, plan, result](const std::vector<FrameRecord>& records) {
    std::vector<keying::KeySessionFrameResult> frames;
    for (const FrameRecord& r : records) {
      if (r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged) {
        frames.push_back(keying::KeySessionFrameResult::FromJson(r.record_json, "key frame " + std::to_string(r.frame)));
        continue;
      }
      // Not keyed in this run (failed or stopped): listed as missing, so the carver leaves it out.
      keying::KeySessionFrameResult missing;
      missing.frame = r.frame;
      for (const auto& b : plan->builds) {
        keying::KeyedCameraFrame c;
        c.record.frame = r.frame;
        c.record.flags = keying::kFlagMissing;
        c.record.warning = "camera " + b.model.camera() + ", frame " + std::to_string(r.frame) +
                           ": not keyed (" + (r.message.empty() ? std::string("the run stopped") : r.message) +
                           "); run the command again";
        missing.cameras.push_back(c);
      }
      frames.push_back(std::move(missing));
    }
    *result = keying::FinishKeySession(*session, *plan, frames);
  };
  return stage;
}

}  // namespace hullcap::distributed
