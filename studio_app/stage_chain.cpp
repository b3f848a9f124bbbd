#include "studio_app/stage_chain.h"

#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "icp/track_stage.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "studio_app/distributed/stage_task.h"

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;

bool Done(const FrameRecord& r) { return r.status == FrameStatus::kOk || r.status == FrameStatus::kFlagged; }

// As the track stage names the hull it read: relative to the session folder when inside it.
std::string Relative(const std::string& path, const std::string& base) {
  std::error_code ec;
  const fs::path rel = fs::relative(path, base, ec);
  if (ec || rel.empty() || rel.string().rfind("..", 0) == 0) return path;
  return rel.string();
}

bool SameFolder(const std::string& a, const std::string& b) {
  return fs::path(a).lexically_normal() == fs::path(b).lexically_normal();
}

// What one frame of one session carries from a stage to the next.
struct Carry {
  std::optional<SilhouetteSet> silhouettes;            // keyed in this run, for the carver
  bool keyed = false;                                  // `keying` holds the key stage's record of the frame
  std::vector<CarveStage::KeyerVerdict> keying;        // as keying.json will say it, per keyed camera
  std::optional<HullSurfaceFrame> hull;                // carved in this run, for the tracker
};

// The carried state of one session's frames; slots are only touched by the thread running the frame.
class SessionCarry {
 public:
  explicit SessionCarry(const std::vector<int>& frames) : slots_(frames.size()) {
    for (std::size_t i = 0; i < frames.size(); ++i) index_[frames[i]] = i;
  }
  Carry& At(int frame) { return slots_.at(index_.at(frame)); }

 private:
  std::map<int, std::size_t> index_;
  std::vector<Carry> slots_;
};

// The key stage's record of a frame (computed now or valid from an earlier run) as the carver's
// verdicts, cameras in the plan's order (keying.json's).
std::vector<CarveStage::KeyerVerdict> Verdicts(const keying::KeyStage& key, const FrameRecord& record) {
  const keying::KeySessionFrameResult r =
      keying::KeySessionFrameResult::FromJson(record.record_json, "key frame " + std::to_string(record.frame));
  const auto& builds = key.plan().builds;
  if (r.cameras.size() != builds.size())
    throw std::runtime_error("key frame " + std::to_string(record.frame) + ": its record lists " +
                             std::to_string(r.cameras.size()) + " cameras, the plan " + std::to_string(builds.size()));
  std::vector<CarveStage::KeyerVerdict> out(builds.size());
  for (std::size_t i = 0; i < builds.size(); ++i)
    out[i] = {builds[i].model.camera(), r.cameras[i].record.flags, r.cameras[i].record.warning};
  return out;
}

}  // namespace

bool ChainableNames(const std::string& prev, const std::string& next) {
  return (prev == "key" && next == "carve") || (prev == "carve" && next == "track");
}

std::string ChainProblem(const BuiltStage& prev, const BuiltStage& next) {
  if (!ChainableNames(prev.name, next.name)) return "the " + next.name + " stage does not take the " + prev.name + " stage's frames in memory";
  if (prev.sessions != next.sessions || prev.per_session.size() != prev.sessions.size() ||
      next.per_session.size() != next.sessions.size())
    return "the stages were built for different sessions";
  for (std::size_t s = 0; s < prev.sessions.size(); ++s) {
    const FrameStage& a = *prev.per_session[s];
    const FrameStage& b = *next.per_session[s];
    const std::string where = " (session " + a.base_dir() + ")";
    if (a.frames() != b.frames()) return "the " + a.name() + " and " + b.name() + " stages compute different frames" + where;
    if (prev.name == "key") {
      const auto& key = dynamic_cast<const keying::KeyStage&>(a);
      const int rig_cameras = prev.sessions[s]->rig().CameraCount();
      const std::set<int> keyed(key.plan().cameras.begin(), key.plan().cameras.end());
      if (int(keyed.size()) != rig_cameras || int(key.plan().cameras.size()) != rig_cameras)
        return "the key stage keys only some of the rig's cameras, the carver reads the others from silhouettes/" + where;
      if (!key.plan().options.write_masks) return "the key stage writes no silhouettes" + where;
    } else {
      const auto& carve = dynamic_cast<const CarveStage&>(a);
      const auto& track = dynamic_cast<const TrackStage&>(b);
      if (track.options().from_previous)
        return "the track stage starts each frame from the previous frame's pose, so its frames run in order" + where;
      if (!SameFolder(TrackHullDir(track.base_dir(), track.options()), carve.out_dir()))
        return "the track stage reads its hulls from another folder than the carver writes them to" + where;
    }
  }
  return "";
}

distributed::ChainedTasks ChainTasks(const std::vector<BuiltStage>& stages) {
  for (std::size_t j = 1; j < stages.size(); ++j)
    if (const std::string why = ChainProblem(stages[j - 1], stages[j]); !why.empty())
      throw std::logic_error("chaining " + stages[j - 1].name + " and " + stages[j].name + ": " + why);
  const std::size_t sessions = stages.at(0).sessions.size();
  auto carries = std::make_shared<std::vector<std::shared_ptr<SessionCarry>>>();
  for (std::size_t s = 0; s < sessions; ++s)
    carries->push_back(std::make_shared<SessionCarry>(stages[0].per_session[s]->frames()));

  distributed::ChainedTasks chain;
  for (std::size_t j = 0; j < stages.size(); ++j) {
    const std::string& name = stages[j].name;
    const bool after_key = j > 0 && stages[j - 1].name == "key";
    const bool before_track = j + 1 < stages.size() && stages[j + 1].name == "track";
    std::vector<distributed::TaskFrames> step;
    for (std::size_t s = 0; s < sessions; ++s) {
      const std::shared_ptr<FrameStage> stage = stages[j].per_session[s];
      const std::shared_ptr<SessionCarry> carry = (*carries)[s];
      distributed::TaskFrames tf = distributed::StageTaskFrames(stage);
      distributed::FrameTask& task = tf.task;
      if (name == "key") {
        auto key = std::static_pointer_cast<keying::KeyStage>(stage);
        task.run = [key, carry](int frame) {
          keying::KeyedFrameset keyed;
          FrameOutcome out = key->RunFrame(frame, &keyed);
          carry->At(frame).silhouettes = key->Silhouettes(keyed);
          return out;
        };
      } else if (name == "carve") {
        auto carve = std::static_pointer_cast<CarveStage>(stage);
        if (after_key)  // the keyer's flags of this run, before it writes keying.json
          task.fingerprint = [carve, carry](int frame) {
            const Carry& c = carry->At(frame);
            if (!c.keyed) throw std::runtime_error("the key stage has no result for frame " + std::to_string(frame));
            return distributed::InputsDigest(carve->base_dir(), carve->Inputs(frame, c.keying));
          };
        task.run = [carve, carry, after_key, before_track](int frame) {
          Carry& c = carry->At(frame);
          SilhouetteSet silhouettes;
          if (c.silhouettes) silhouettes = std::move(*c.silhouettes);
          else if (after_key) silhouettes = carve->ReadSilhouettes(frame, c.keying);  // keyed by an earlier run
          else silhouettes = carve->ReadSilhouettes(frame);
          c.silhouettes.reset();
          FrameCarveRecord kept;
          SurfaceCloud surface;
          FrameOutcome out = carve->RunOn(silhouettes, &kept, before_track ? &surface : nullptr);
          // The tracker takes what it would read back: the surface file when one was written.
          if (before_track && carve->options().write_surface && surface.size() > 0) {
            HullSurfaceFrame h;
            h.frame = frame;
            h.points = std::move(surface.points);
            h.normals = std::move(surface.normals);
            h.source = Relative(HullFiles(carve->out_dir()).Surface(frame), carve->base_dir());
            h.cut_faces = kept.result.touched_faces;  // what carve.json will say of the frame
            c.hull = std::move(h);
          }
          return out;
        };
      } else if (name == "track") {
        auto track = std::static_pointer_cast<TrackStage>(stage);
        task.run = [track, carry](int frame) {
          Carry& c = carry->At(frame);
          // Carved by an earlier run, or no surface file: read as the track stage reads it.
          const HullSurfaceFrame hull = c.hull ? std::move(*c.hull) : track->ReadHull(frame);
          c.hull.reset();
          return track->RunOn(hull);
        };
      }
      step.push_back(std::move(tf));
    }
    chain.steps.push_back(std::move(step));
  }

  std::vector<std::shared_ptr<keying::KeyStage>> keys;
  if (stages[0].name == "key")
    for (const auto& st : stages[0].per_session) keys.push_back(std::static_pointer_cast<keying::KeyStage>(st));
  const std::size_t last = stages.size() - 1;
  std::vector<std::string> names;
  for (const BuiltStage& st : stages) names.push_back(st.name);
  chain.after = [carries, keys, last, names](int step, int session, int frame, const FrameRecord& record) {
    Carry& c = (*carries)[std::size_t(session)]->At(frame);
    if (std::size_t(step) == last) {
      c = Carry();  // the frame has been through every stage
      return;
    }
    if (names[std::size_t(step)] == "key") {
      c.keyed = false;
      c.keying.clear();
      if (!Done(record)) {
        c.silhouettes.reset();
        return;
      }
      try {
        c.keying = Verdicts(*keys[std::size_t(session)], record);
        c.keyed = true;
      } catch (const std::exception&) {
        c.silhouettes.reset();  // the carver's fingerprint then fails the frame, naming it
      }
    } else if (names[std::size_t(step)] == "carve") {
      c.silhouettes.reset();
      if (!Done(record)) c.hull.reset();
    }
  };
  return chain;
}

}  // namespace hullcap::app
