// hullcap record: record the studio's cameras (a rig's GigE Vision cameras, or the simulated studio
// through in-process Aravis fake cameras) into a raw, crash-safe recording; convert recordings to
// the session format and back (docs/capture.md).
//
//   hullcap record --rig rig.json --profile studio.json --out take1 --seconds 60
//   hullcap record --simulated --play sim_session --out take1 --session take1_session
//   hullcap record to-session take1 --out take1_session
//   hullcap record from-session some_session --out take2
//   hullcap record check take1
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "capture/capture_profile.h"
#include "capture/keying/clean_plate_stats.h"
#include "capture/keying/key_frame.h"
#include "capture/keying/keyer_model.h"
#include "capture/recorder.h"
#include "capture/recording_convert.h"
#include "capture/recording_reader.h"
#include "capture/session_playback.h"
#include "common/atomic_file.h"
#include "common/image_codec.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"
#include "session/session.h"
#include "sim/motion.h"
#include "sim/performer.h"
#include "sim/studio_renderer.h"
#include "studio_app/app_progress.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

struct RecordArgs {
  std::string out;
  std::string rig;
  std::string profile;
  double seconds = 0;  // 0 = not given: 4 s, or a simulated performance once
  long long framesets = 0;
  bool simulated = false;
  std::string on_camera_lost = "continue";
  double camera_lost_after = 1.0;
  std::string play;  // session to play through the simulated cameras
  std::string motion = "gestures";
  int frames = 60;
  bool loop = false;  // repeat the rendered take until --seconds, --framesets or Ctrl-C
  double height = 1.75;
  std::uint32_t body_seed = 1;
  std::uint64_t seed = 1;
  std::string pixel_format;
  std::string trigger;
  double fps = 0;
  std::string fsync = "interval";
  std::string priority = "realtime";
  std::string session;  // convert to this session afterwards
  std::string kind = "performance";
  std::string live_key;     // folder for the live silhouettes
  std::string clean_plate;  // session whose clean plates the live keyer uses
  bool quiet = false;
};

Rig DefaultSimulatedRig() {
  RingRigOptions ro;
  ro.name = "studio16_640x480";
  ro.width = 640;
  ro.height = 480;
  return MakeRingRig(ro);
}

// The simulated performer rendered live (prepared before streaming): each frameset is rendered
// once for all cameras, then handed out camera by camera.
capture::SimulatedStudioOptions RenderedStudio(const Rig& rig, const RecordArgs& a) {
  struct State {
    std::unique_ptr<sim::Performer> performer;
    std::unique_ptr<sim::StudioRenderer> renderer;
    sim::Motion motion;
    double fps;
    Eigen::Vector3d place;
    std::uint64_t seed;
    std::mutex mutex;
    std::uint64_t cached = ~0ull;
    std::vector<sim::RenderedView> views;
  };
  auto s = std::make_shared<State>();
  sim::PerformerOptions po;
  po.height = a.height;
  po.seed = a.body_seed;
  if (const std::string e = po.Check(); !e.empty()) throw InputError("record --simulated: performer " + e);
  s->performer = std::make_unique<sim::Performer>(po);
  s->renderer = std::make_unique<sim::StudioRenderer>(rig, sim::StudioOptions{});
  s->motion = sim::ParseMotion(a.motion);
  s->fps = a.fps > 0 ? a.fps : 30.0;
  s->place = Eigen::Vector3d(rig.capture_volume.Centre().x(), rig.capture_volume.Centre().y(), 0.0);
  s->seed = a.seed;
  capture::SimulatedStudioOptions studio;
  studio.prepared_frames = a.frames;
  studio.provider = [s](int camera, std::uint64_t seq, cv::Mat& out) {
    std::lock_guard<std::mutex> lock(s->mutex);
    if (s->cached != seq) {
      sim::SimPose pose = sim::MotionPoseAt(s->motion, *s->performer, double(seq) / s->fps);
      pose.root_position += s->place;
      s->views = s->renderer->RenderFrameset(*s->performer, pose, s->seed * 1000003ull + seq);
      s->cached = seq;
    }
    out = s->views[std::size_t(camera)].image;
  };
  return studio;
}

// The keyer on the live hook: silhouettes of the latest frameset the keyer could take (the
// recording never waits for it), written once a second as <dir>/<camera>.png with <dir>/live.json.
struct LiveKeyer {
  std::vector<keying::KeyerModel> models;
  std::string dir;
  std::atomic<long long> keyed{0};
  std::chrono::steady_clock::time_point last_write{};
};

std::shared_ptr<LiveKeyer> MakeLiveKeyer(const Rig& rig, const std::string& plate_session, const std::string& dir) {
  auto k = std::make_shared<LiveKeyer>();
  k->dir = dir;
  const Session plates = Session::Open(plate_session);
  for (const Camera& c : rig.cameras) {
    const int pc = plates.rig().FindCamera(c.name);
    std::vector<cv::Mat> images;
    for (int i = 0; pc >= 0 && i < plates.CleanPlateCount(pc); ++i) {
      cv::Mat m = plates.ReadCleanPlate(pc, i);
      if (!m.empty()) images.push_back(m);
    }
    const keying::CleanPlateStats stats = keying::ComputeCleanPlateStats(c.name, c.width, c.height, images);
    k->models.push_back(keying::KeyerModel::Build(c.name, c.width, c.height, stats, keying::KeyerOptions{}));
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create the live silhouette folder '" + dir + "': " + ec.message());
  return k;
}

void KeyLive(LiveKeyer& k, const capture::LiveFrameset& f) {
  const std::vector<keying::KeyResult> r = keying::KeyFrameset(k.models, f.images, int(f.seq));
  ++k.keyed;
  const auto now = std::chrono::steady_clock::now();
  if (now - k.last_write < std::chrono::seconds(1)) return;
  k.last_write = now;
  ojson live;
  live["seq"] = f.seq;
  ojson cams = ojson::array();
  for (std::size_t c = 0; c < r.size(); ++c) {
    cams.push_back({{"camera", f.cameras[c]},
                    {"foreground_fraction", r[c].foreground_fraction},
                    {"flags", keying::FlagNames(r[c].flags)}});
    if (r[c].mask.empty()) continue;
    const std::vector<std::uint8_t> png = EncodePng(r[c].mask, 1);
    WriteFileAtomically((fs::path(k.dir) / (f.cameras[c] + ".png")).string(), png.data(), png.size());
  }
  live["cameras"] = cams;
  WriteFileAtomically((fs::path(k.dir) / "live.json").string(), live.dump(2) + "\n");
}

void WriteOptions(const std::string& dir, const ojson& options) {
  WriteFileAtomically((fs::path(dir) / "record_options.json").string(), options.dump(2) + "\n");
}

// Session fields of a played-back simulated session that stay true for its recording.
void CarryOverSimulation(const std::string& played, const std::string& session_dir) {
  const fs::path src(played), dst(session_dir);
  std::error_code ec;
  std::vector<std::string> carried;
  for (const char* sub : {"ground_truth", "clean_plate"})
    if (fs::is_directory(src / sub, ec)) {
      fs::copy(src / sub, dst / sub, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
      if (ec) throw InputError("cannot copy " + (src / sub).string() + " into the session: " + ec.message());
      carried.push_back(sub);
    }
  const std::string path = (dst / "session.json").string();
  SessionInfo info = ParseSessionInfo(ReadFile(path), path);
  const ojson played_json = ojson::parse(ReadFile((src / "session.json").string()));
  ojson extra = ojson::parse(info.extra_json);
  for (const char* key : {"simulated", "ground_truth"})
    if (played_json.contains(key)) extra[key] = played_json[key];
  extra["capture"]["played_session"] = fs::absolute(src).string();
  extra["capture"]["copied_from_played_session"] = carried;  // not filmed: taken as they are
  info.extra_json = extra.dump();
  WriteFileAtomically(path, SessionInfoToJson(info));
}

void Record(const RecordArgs& a) {
  capture::RecordOptions o;
  o.out_dir = a.out;
  o.kind = a.kind;
  if (!a.profile.empty()) o.profile = capture::LoadCaptureProfile(a.profile);
  if (!a.pixel_format.empty() && !capture::ParsePixelFormat(a.pixel_format, &o.profile.pixel_format))
    throw InputError("--pixel-format '" + a.pixel_format + "' is not one of " + capture::PixelFormatList());
  if (!a.trigger.empty()) {
    if (a.trigger == "free_run") o.profile.trigger = capture::TriggerMode::kFreeRun;
    else if (a.trigger == "software") o.profile.trigger = capture::TriggerMode::kSoftware;
    else if (a.trigger == "line") o.profile.trigger = capture::TriggerMode::kLine;
    else throw InputError("--trigger must be free_run, software or line");
  }
  if (a.fps > 0) o.profile.frame_rate = a.fps;
  if (!capture::ParseFsyncPolicy(a.fsync, &o.writer.fsync))
    throw InputError("--fsync must be none, interval or every_frameset");
  if (!capture::ParseStreamPriority(a.priority, &o.priority))
    throw InputError("--priority must be realtime, high or normal");
  if (!capture::ParseCameraLostPolicy(a.on_camera_lost, &o.on_camera_lost))
    throw InputError("--on-camera-lost must be continue or stop");
  o.camera_lost_timeout_s = a.camera_lost_after;
  // Told the moment it happens, not only in the summary.
  o.notice = [](const std::string& m) { std::fprintf(stderr, "WARNING: %s\n", m.c_str()); };
  o.seconds = a.seconds;
  if (o.seconds == 0 && a.framesets == 0 && !a.simulated) o.seconds = 4.0;
  o.max_framesets = a.framesets;
  std::string source = "cameras of the rig";
  if (a.loop && (!a.simulated || !a.play.empty()))
    throw InputError("--loop repeats a rendered take: it needs --simulated without --play");
  if (a.simulated) {
    o.simulated = true;
    if (!a.play.empty()) {
      const capture::SessionPlayback p = capture::PlaySession(a.play);
      o.rig = p.session->rig();
      o.simulation = p.studio;
      o.frame_offset = p.first_frame;
      o.last_seq = p.frame_count - 1;
      if (a.fps <= 0) o.profile.frame_rate = p.session->info().fps;
      o.kind = ToString(p.session->info().kind);
      source = "simulated studio playing " + a.play + " (" + std::to_string(p.frame_count) + " frames)";
    } else {
      o.rig = a.rig.empty() ? DefaultSimulatedRig() : LoadRig(ResolveRigFile(a.rig, "--rig"));
      o.simulation = RenderedStudio(o.rig, a);
      o.last_seq = a.loop ? -1 : a.frames - 1;
      source = "simulated studio rendering '" + a.motion + "' (" + std::to_string(a.frames) + " frames" +
               (a.loop ? ", repeated" : "") + ")";
    }
    auto bar = std::make_shared<ProgressBar>("prepare", !a.quiet);
    o.simulation.progress = [bar](int done, int total) { bar->Update(done, total); };
  } else {
    if (a.rig.empty()) throw InputError("record: give --rig (the studio's cameras) or --simulated");
    o.rig = LoadRig(ResolveRigFile(a.rig, "--rig"));
  }
  std::shared_ptr<LiveKeyer> keyer;
  if (!a.live_key.empty()) {
    const std::string plates = !a.clean_plate.empty() ? a.clean_plate : a.play;
    if (plates.empty())
      throw InputError("--live-key needs clean plates: give --clean-plate SESSION (or --play a session that has them)");
    keyer = MakeLiveKeyer(o.rig, plates, a.live_key);
    o.live_hook = [keyer](const capture::LiveFrameset& f) { KeyLive(*keyer, f); };
  }
  if (!a.quiet)
    o.progress = [](const capture::CaptureStats& s) { std::fprintf(stderr, "%s\n", s.LiveLine().c_str()); };
  g_stop = false;
  o.stop = &g_stop;
  auto old_int = std::signal(SIGINT, OnSignal);
  auto old_term = std::signal(SIGTERM, OnSignal);
  std::printf("recording %s into %s (%s, %s, %.0f fps; Ctrl-C stops cleanly)\n", source.c_str(), a.out.c_str(),
              capture::PixelFormatName(o.profile.pixel_format), capture::TriggerModeName(o.profile.trigger),
              o.profile.frame_rate);
  capture::RecordResult r;
  try {
    r = capture::Record(o);
  } catch (...) {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    throw;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (!r.priority_note.empty()) std::printf("note: %s\n", r.priority_note.c_str());
  for (const capture::FeatureReport& f : r.configuration)
    if (!f.note.empty()) std::printf("note: %s\n", f.Describe().c_str());
  for (const std::string& line : r.stats.Table()) std::printf("%s\n", line.c_str());
  std::printf("%s\n", r.Summary().c_str());
  if (keyer)
    std::printf("live keying: %llu framesets keyed, %llu skipped while the keyer was busy; silhouettes in %s\n",
                (unsigned long long)r.live_framesets, (unsigned long long)r.live_skipped, a.live_key.c_str());

  ojson opts;
  opts["command"] = "record";
  opts["out"] = a.out;
  opts["rig"] = a.rig;
  opts["profile"] = a.profile;
  opts["seconds"] = o.seconds;
  opts["framesets"] = a.framesets;
  opts["simulated"] = a.simulated;
  opts["play"] = a.play;
  if (a.simulated && a.play.empty()) {
    opts["motion"] = a.motion;
    opts["frames"] = a.frames;
    opts["loop"] = a.loop;
    opts["height"] = a.height;
    opts["body_seed"] = a.body_seed;
    opts["seed"] = a.seed;
  }
  opts["pixel_format"] = capture::PixelFormatName(o.profile.pixel_format);
  opts["fsync"] = a.fsync;
  opts["priority"] = a.priority;
  opts["on_camera_lost"] = a.on_camera_lost;
  opts["camera_lost_after"] = a.camera_lost_after;
  opts["live_key"] = a.live_key;
  opts["clean_plate"] = a.clean_plate;
  opts["status"] = capture::RecordStatusName(r.status);
  try {
    WriteOptions(a.out, opts);
  } catch (const InputError&) {
    // A full disk may refuse even this small file; the recording itself is intact.
  }
  if (!r.ok()) throw InputError(r.message);
  if (!a.session.empty()) {
    const capture::Recording rec = capture::Recording::Open(a.out);
    capture::SessionExportOptions eo;
    eo.session_dir = a.session;
    ProgressBar bar("session", !a.quiet);
    eo.progress = [&bar](int done, int total) { bar.Update(done, total); };
    const capture::SessionExportResult ex = capture::ExportSession(rec, eo);
    bar.Finish();
    if (a.simulated && !a.play.empty()) CarryOverSimulation(a.play, a.session);
    std::printf("%s\n", ex.Summary().c_str());
  }
}

void ToSession(const std::string& rec_dir, capture::SessionExportOptions eo, const std::string& demosaic, bool quiet) {
  if (!capture::ParseDemosaic(demosaic, &eo.demosaic))
    throw InputError("--demosaic must be bilinear, edge_aware or vng");
  const capture::Recording rec = capture::Recording::Open(rec_dir);
  if (!rec.tail_note().empty()) std::printf("note: %s\n", rec.tail_note().c_str());
  for (const std::string& lost : rec.LostCameras()) std::printf("note: %s\n", lost.c_str());
  if (rec.state() == "recording")
    std::printf("note: the recorder of %s did not finish (killed?); converting its %d complete framesets\n",
                rec_dir.c_str(), rec.FramesetCount());
  ProgressBar bar("session", !quiet);
  eo.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const capture::SessionExportResult ex = capture::ExportSession(rec, eo);
  bar.Finish();
  for (std::size_t i = 0; i < ex.flagged.size() && i < 20; ++i) std::printf("  %s\n", ex.flagged[i].c_str());
  if (ex.flagged.size() > 20) std::printf("  ... %zu more flagged framesets (session.json \"capture\")\n", ex.flagged.size() - 20);
  std::printf("%s\n", ex.Summary().c_str());
  ojson opts;
  opts["command"] = "record to-session";
  opts["recording"] = rec_dir;
  opts["out"] = eo.session_dir;
  opts["demosaic"] = demosaic;
  opts["png_compression"] = eo.writer.png_compression;
  opts["first"] = eo.first_frameset;
  opts["count"] = eo.frameset_count;
  WriteOptions(eo.session_dir, opts);
}

void FromSession(const std::string& session_dir, capture::RecordingImportOptions io, const std::string& pixel_format,
                 bool quiet) {
  if (!capture::ParsePixelFormat(pixel_format, &io.format))
    throw InputError("--pixel-format '" + pixel_format + "' is not one of " + capture::PixelFormatList());
  ProgressBar bar("recording", !quiet);
  io.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const capture::RecordingImportResult r = capture::ImportSession(session_dir, io);
  bar.Finish();
  std::printf("%s\n", r.Summary().c_str());
  ojson opts;
  opts["command"] = "record from-session";
  opts["session"] = session_dir;
  opts["out"] = io.recording_dir;
  opts["pixel_format"] = pixel_format;
  WriteOptions(io.recording_dir, opts);
}

void Check(const std::string& rec_dir) {
  const capture::Recording rec = capture::Recording::Open(rec_dir);
  std::printf("recording %s: %zu cameras, %.2f fps, state '%s', source %s\n", rec_dir.c_str(), rec.cameras().size(),
              rec.fps(), rec.state().c_str(), rec.source().c_str());
  if (!rec.tail_note().empty()) std::printf("note: %s\n", rec.tail_note().c_str());
  const capture::RecordingCheckResult c = rec.Check();
  for (std::size_t i = 0; i < c.issues.size() && i < 20; ++i) std::printf("  %s\n", c.issues[i].Describe().c_str());
  std::printf("%s\n", c.Summary().c_str());
  if (!c.ok()) throw InputError(std::to_string(c.issues.size()) + " frames of " + rec_dir + " are damaged");
}

void AddRecordCommand(CLI::App& app) {
  auto a = std::make_shared<RecordArgs>();
  auto* cmd = app.add_subcommand("record", "Record the cameras (or the simulated studio); convert recordings");
  cmd->add_option("--out", a->out, "Recording folder to create");
  cmd->add_option("--rig", a->rig, "Rig file or preset name: its cameras (by serial) and image sizes");
  cmd->add_option("--profile", a->profile, "Capture profile JSON (pixel format, exposure, trigger, ...)");
  cmd->add_option("--seconds", a->seconds,
                  "Stop after this long (default: 4 s; a simulated performance plays once)");
  cmd->add_option("--framesets", a->framesets, "Stop after this many framesets");
  cmd->add_flag("--simulated", a->simulated, "Record the simulated studio through in-process Aravis fake cameras");
  cmd->add_option("--play", a->play, "With --simulated: a session (e.g. from `hullcap simulate`) the cameras show");
  cmd->add_option("--motion", a->motion, "With --simulated, no --play: the performer's motion")->capture_default_str();
  cmd->add_option("--frames", a->frames, "With --simulated, no --play: frames to render and record")->capture_default_str();
  cmd->add_flag("--loop", a->loop,
                "With --simulated, no --play: repeat the rendered frames until --seconds, --framesets or Ctrl-C "
                "(long test takes: the frame numbers go on, the pictures repeat)");
  cmd->add_option("--height", a->height, "With --simulated: the performer's height, metres")->capture_default_str();
  cmd->add_option("--body-seed", a->body_seed, "With --simulated: the performer's proportions seed");
  cmd->add_option("--seed", a->seed, "With --simulated: sensor noise seed");
  cmd->add_option("--pixel-format", a->pixel_format, "Override the profile's pixel format (Mono8, BayerRG8, RGB8, ...)");
  cmd->add_option("--trigger", a->trigger, "Override the profile's trigger: free_run, software or line");
  cmd->add_option("--fps", a->fps, "Override the profile's frame rate, Hz");
  cmd->add_option("--fsync", a->fsync, "none, interval or every_frameset")->capture_default_str();
  cmd->add_option("--priority", a->priority, "Stream thread priority: realtime, high or normal")->capture_default_str();
  cmd->add_option("--on-camera-lost", a->on_camera_lost,
                  "When a camera stops delivering mid-take: continue (without it, its frames flagged) or stop")
      ->capture_default_str();
  cmd->add_option("--camera-lost-after", a->camera_lost_after,
                  "Seconds of silence (while the other cameras deliver) after which a camera is lost")
      ->capture_default_str();
  cmd->add_option("--session", a->session, "Convert the recording to this session folder afterwards");
  cmd->add_option("--kind", a->kind, "Session kind on conversion: performance, scan, clean_plate")->capture_default_str();
  cmd->add_option("--live-key", a->live_key, "Key the latest frameset live; silhouettes into this folder");
  cmd->add_option("--clean-plate", a->clean_plate, "Session with clean plates for --live-key (default: --play's)");
  cmd->add_flag("--quiet", a->quiet, "No live statistics");
  cmd->require_subcommand(0, 1);

  auto* ts = cmd->add_subcommand("to-session", "Convert a recording to a session (frames/<camera>/<index>.png)");
  auto ts_rec = std::make_shared<std::string>();
  auto ts_opts = std::make_shared<capture::SessionExportOptions>();
  auto ts_demosaic = std::make_shared<std::string>("bilinear");
  ts->add_option("recording", *ts_rec, "Recording folder")->required();
  ts->add_option("--out", ts_opts->session_dir, "Session folder to create")->required();
  ts->add_option("--demosaic", *ts_demosaic, "bilinear, edge_aware or vng")->capture_default_str();
  ts->add_option("--png-compression", ts_opts->writer.png_compression, "0..9")->capture_default_str();
  ts->add_option("--kind", ts_opts->kind, "Session kind (default: the recording's)");
  ts->add_option("--first", ts_opts->first_frameset, "First frameset to convert (index position)");
  ts->add_option("--count", ts_opts->frameset_count, "Framesets to convert (default: all)");
  ts->add_flag("--quiet", a->quiet, "No progress display");
  ts->callback([=] { ToSession(*ts_rec, *ts_opts, *ts_demosaic, a->quiet); });

  auto* fsess = cmd->add_subcommand("from-session", "Convert a session into a raw recording");
  auto fs_session = std::make_shared<std::string>();
  auto fs_opts = std::make_shared<capture::RecordingImportOptions>();
  auto fs_pf = std::make_shared<std::string>("RGB8");
  fsess->add_option("session", *fs_session, "Session folder")->required();
  fsess->add_option("--out", fs_opts->recording_dir, "Recording folder to create")->required();
  fsess->add_option("--pixel-format", *fs_pf, "Sensor format to store (RGB8 keeps 8-bit sessions exactly)")
      ->capture_default_str();
  fsess->add_flag("--quiet", a->quiet, "No progress display");
  fsess->callback([=] { FromSession(*fs_session, *fs_opts, *fs_pf, a->quiet); });

  auto* chk = cmd->add_subcommand("check", "Verify every frame of a recording against its checksums");
  auto chk_rec = std::make_shared<std::string>();
  chk->add_option("recording", *chk_rec, "Recording folder")->required();
  chk->callback([=] { Check(*chk_rec); });

  cmd->callback([cmd, a] {
    if (!cmd->get_subcommands().empty()) return;  // a conversion ran
    if (a->out.empty()) throw InputError("record: give --out (the recording folder to create)");
    Record(*a);
  });
}

}  // namespace

HULLCAP_COMMAND(record, AddRecordCommand);

}  // namespace hullcap::app
