// hullcap batch SESSION...: runs per-frame stages over several sessions with the frame runner
// (docs/distributed.md). Under `mpirun` / `srun` the frames of all sessions are pooled and spread over
// the ranks; alone it runs them in this process. Frames already done (valid for the current inputs
// and options) are skipped, so a stopped batch is finished by running the same command again.
#include "studio_app/commands.h"

#ifdef HULLCAP_HAVE_DISTRIBUTED

#include "carve/session_carver.h"
#include "rigs/atomic_file.h"
#include "rigs/input_error.h"
#include "rigs/session.h"
#include "rigs/voxel_grid.h"
#include "studio_app/distributed/fingerprint.h"
#include "studio_app/distributed/frame_runner.h"
#include "studio_app/distributed/run_options_cli.h"
#include "studio_app/distributed/session_digest_stage.h"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;
using distributed::FrameOutcome;
using distributed::FrameRecord;
using distributed::FrameStatus;
using distributed::FrameTask;

struct BatchArgs {
  std::vector<std::string> sessions;
  std::vector<std::string> stages{"digest"};
  std::string stats_file;
  bool quiet = false;
  distributed::RunFlags run;
  SessionCarveOptions carve;
};

std::string FrameName(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

// The carve stage, one frame at a time: CarveSession over that frame alone, into a scratch folder
// of this process, whose hull files are then renamed into <session>/hulls/; rank 0 merges the
// frames' entries into carve.json as `hullcap carve` writes it. (To be replaced by a per-frame
// function of carve/session_carver.h when it has one: docs/distributed.md, "Adding a stage".)
FrameTask MakeCarveTask(std::shared_ptr<const Session> session, const SessionCarveOptions& base) {
  if (const std::string e = base.Check(); !e.empty()) throw InputError("carve options: " + e);
  const std::string dir = session->dir();
  const std::string out = base.out_dir.empty() ? dir + "/hulls" : base.out_dir;
  const std::string options_json = CarveOptionsToJson(base);
  if (!fs::is_directory(dir + "/silhouettes"))
    throw InputError("session '" + dir + "' has no silhouettes/ folder: run 'hullcap key' first");
  FrameTask task;
  task.stage = "carve";
  task.base_dir = dir;
  task.ledger_dir = out + "/frame_records";
  task.output_dirs = {out};
  task.fingerprint = [session, dir, options_json](int frame) {
    distributed::Fingerprint fp(dir);
    fp.Add("options", options_json);
    fp.AddFile(dir + "/" + session->info().rig_file);
    fp.AddFile(dir + "/silhouettes/keying.json");  // the keyer's per-frame flags
    for (const Camera& c : session->rig().cameras) fp.AddFile(dir + "/silhouettes/" + c.name + "/" + FrameName(frame) + ".png");
    fp.AddFile(dir + "/ground_truth/occupancy/" + FrameName(frame) + ".occ");
    return fp.Digest();
  };
  task.run = [dir, out, base](int frame) {
    const std::string scratch = out + "/.frame-" + FrameName(frame) + "-" + std::to_string(::getpid());
    std::error_code ec;
    fs::remove_all(scratch, ec);
    SessionCarveOptions o = base;
    o.first_frame = frame;
    o.frame_count = 1;
    o.out_dir = scratch;
    CarveSession(dir, o);
    const nlohmann::json index = nlohmann::json::parse(ReadFile(scratch + "/carve.json"));
    const nlohmann::json& entry = index.at("frames").at(0);
    FrameOutcome outcome;
    for (const auto& f : fs::directory_iterator(scratch)) {
      const std::string name = f.path().filename().string();
      if (name == "carve.json" || name == "carve_options.json") continue;
      fs::rename(f.path(), out + "/" + name);  // atomic; the file was complete in the scratch folder
      outcome.outputs.push_back(out + "/" + name);
    }
    fs::remove_all(scratch, ec);
    outcome.record_json = entry.dump();
    if (entry.value("flagged", false)) {
      outcome.status = FrameStatus::kFlagged;
      std::string why = entry.value("reason", "");
      for (const auto& u : entry.value("unknown_cameras", nlohmann::json::array()))
        why += (why.empty() ? "" : "; ") + u.value("camera", "?") + " silhouette " + u.value("why", "?");
      outcome.message = "carve frame " + std::to_string(frame) + ": " + why;
    }
    return outcome;
  };
  task.finish = [session, dir, out, base, options_json](const std::vector<FrameRecord>& records) {
    nlohmann::json frames = nlohmann::json::array();
    int carved = 0, flagged = 0;
    for (const FrameRecord& r : records) {
      if (r.status != FrameStatus::kOk && r.status != FrameStatus::kFlagged) continue;
      frames.push_back(nlohmann::json::parse(r.record_json));
      ++carved;
      flagged += r.status == FrameStatus::kFlagged;
    }
    const VoxelGrid grid = VoxelGrid::Over(session->rig().capture_volume, base.carve.voxel_size);
    nlohmann::json j;  // the layout of CarveSession's carve.json
    j["format"] = "hullcap-hulls/1";
    j["session"] = dir;
    j["complete"] = carved == int(records.size());
    j["options"] = nlohmann::json::parse(options_json);
    j["grid"] = {{"origin", {grid.origin.x(), grid.origin.y(), grid.origin.z()}},
                 {"voxel_size", grid.voxel_size},
                 {"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}}};
    j["frames_carved"] = carved;
    j["frames_flagged"] = flagged;
    j["frames"] = std::move(frames);
    std::error_code ec;
    fs::create_directories(out, ec);
    WriteFileAtomically(out + "/carve_options.json", options_json);
    WriteFileAtomically(out + "/carve.json", j.dump(1) + "\n");
    if (carved == int(records.size())) {  // scratch folders of processes killed mid-frame
      for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_directory() && it->path().filename().string().rfind(".frame-", 0) == 0) fs::remove_all(it->path(), ec);
    }
  };
  return task;
}

// A stage the batch can run: builds the stage's frame task for one session. Stages whose commands
// expose a per-frame function are added here (docs/distributed.md, "Adding a stage").
using StageFactory = std::function<FrameTask(std::shared_ptr<const Session>, const BatchArgs&)>;

const std::map<std::string, StageFactory>& Stages() {
  static const std::map<std::string, StageFactory> stages{
      {"digest", [](std::shared_ptr<const Session> s, const BatchArgs&) { return distributed::MakeDigestTask(std::move(s)); }},
      {"carve", [](std::shared_ptr<const Session> s, const BatchArgs& a) { return MakeCarveTask(std::move(s), a.carve); }},
  };
  return stages;
}

std::string StageList() {
  std::string names;
  for (const auto& [name, factory] : Stages()) names += (names.empty() ? "" : ", ") + name;
  return names;
}

void RunBatch(const BatchArgs& a) {
  distributed::RunOptions ro = distributed::ApplyRunFlags(a.run);
  if (a.quiet) ro.progress_seconds = 0;
  const bool coordinator = distributed::IsCoordinatorProcess(ro.mpi);
  if (a.stages.empty()) throw InputError("--stages: name at least one stage (" + StageList() + ")");
  for (const std::string& stage : a.stages)
    if (!Stages().count(stage))
      throw InputError("--stages: unknown stage '" + stage + "' (the batch runs: " + StageList() + ")");

  std::vector<std::shared_ptr<const Session>> sessions;
  for (const std::string& dir : a.sessions) sessions.push_back(std::make_shared<const Session>(Session::Open(dir)));

  std::ostringstream stats;
  bool complete = true;
  // Stage after stage (a stage reads what the one before wrote); the frames of all sessions in one run.
  for (const std::string& stage : a.stages) {
    std::vector<distributed::TaskFrames> tasks;
    for (const auto& s : sessions) tasks.push_back({Stages().at(stage)(s, a), distributed::SessionFrames(*s)});
    if (coordinator && !a.quiet) {
      std::printf("batch: %s over %zu session%s\n", stage.c_str(), sessions.size(), sessions.size() == 1 ? "" : "s");
      std::fflush(stdout);
    }
    const distributed::RunSummary r = distributed::RunFrameTasks(tasks, ro);
    complete = complete && r.complete();
    if (!r.coordinator) continue;
    for (std::size_t i = 0; i < r.tasks.size(); ++i)
      std::printf("  %s: %s", sessions[i]->dir().c_str(), r.tasks[i].Summary().c_str());
    std::printf("%s", r.RanksSummary().c_str());
    std::fflush(stdout);
    stats << (stats.tellp() > 0 ? "," : "[") << r.StatsJson();
  }
  // One JSON array: the figures of each stage, in order.
  if (coordinator && !a.stats_file.empty())
    WriteFileAtomically(a.stats_file, stats.tellp() > 0 ? stats.str() + "]\n" : std::string("[]\n"));
  if (!complete)
    throw std::runtime_error("some frames failed or were not computed (listed above); run the same command again to "
                             "compute just those");
}

void AddBatchCommand(CLI::App& app) {
  auto a = std::make_shared<BatchArgs>();
  auto* batch = app.add_subcommand(
      "batch", "Run per-frame stages over sessions, spread over MPI ranks when launched by mpirun/srun");
  batch->add_option("sessions", a->sessions, "Session folders (on storage every rank can read)")->required();
  batch->add_option("--stages", a->stages, "Stages, in order: " + StageList())->delimiter(',')->capture_default_str();
  distributed::AddRunFlags(batch, &a->run);
  batch->add_option("--voxel", a->carve.carve.voxel_size, "carve: voxel edge in metres")->capture_default_str();
  batch->add_option("--tolerate", a->carve.carve.max_rejections, "carve: keep voxels rejected by at most this many cameras")
      ->capture_default_str();
  batch->add_option("--stats", a->stats_file, "Write the per-rank figures of each stage (a JSON array) to this file");
  batch->add_flag("--quiet", a->quiet, "Only the summaries");
  batch->callback([a] { RunBatch(*a); });
}
}  // namespace

HULLCAP_COMMAND(batch, AddBatchCommand);

}  // namespace hullcap::app

#endif  // HULLCAP_HAVE_DISTRIBUTED
