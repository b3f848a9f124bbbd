// hullcap live: framesets through key -> carve -> track in memory, pipelined across frames
// (live/live_pipeline.h), with figures at the end (docs/live.md). The source is a session played
// back at its frame rate (--play; its frames read into memory first), a simulated take filmed by
// the in-process Aravis fake cameras (--simulated), or the rig's own cameras (--rig), opened as
// `hullcap record` opens them (capture/rig_cameras.h). The live window (studio_app/live_window/) shows
// hull, skeleton, camera images and counters unless --no-window; it runs on this (the main) thread
// while the source hands framesets in from its own.
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "capture/camera_array.h"
#include "capture/capture_profile.h"
#include "capture/recorder.h"
#include "capture/rig_cameras.h"
#include "capture/keying/key_session.h"
#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "icp/track_stage.h"
#include "live/live_pipeline.h"
#include "live/session_player.h"
#include "capture/pixel_format.h"
#include "capture/session_playback.h"
#include "rigs/rig_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "sim/simulate.h"
#include "studio_app/stream/osc_skeleton_sender.h"
#include "studio_app/stream/skeleton_stream_rig.h"
#include "studio_app/stream/skeleton_stream_sender.h"
#include "studio_app/live_window/live_window.h"
#include "studio_app/report/headless_display.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>
#include <unistd.h>

namespace hullcap::app {

namespace {

struct LiveCommand {
  std::string play;
  bool simulated = false;
  std::string rig_file;  // --simulated: the rig rendered ("" = the 16-camera 640x480 ring); else the rig filmed
  std::string profile;   // --rig: the capture profile ("" = the default profile)
  std::string priority = "realtime";   // --rig: of the cameras' stream threads
  std::string on_camera_lost = "continue";
  double camera_lost_after = 1.0;      // seconds of silence
  int sim_frames = 30;
  std::string sim_out;   // --simulated: where the take is rendered ("" = a temporary folder, removed)
  std::string clean_plate;  // "" = the played session's own clean_plate/ (--rig: required)
  std::string template_path;
  double voxel = 0.01;
  double duration = 10;
  double fps = 0;  // 0 = the session's
  int preload = 30;
  int queue = 2;
  int in_flight = 3;
  bool wait = false;
  bool from_template = false;
  bool full_search = false;   // rank every root start on every frame (the fit before the start pose was tried first)
  std::string stats;
  std::string record;         // --simulated, --rig: also record the raw take here, as `hullcap record` does
  bool stream = false;        // send every pose as a skeleton stream (docs/streaming.md)
  std::string stream_to;      // HOST:PORT; implies stream
  std::string osc_to;         // HOST:PORT: every pose as OSC bundles too
  stream::StreamRigOptions stream_rig;
  bool no_window = false;
  std::string screenshot;     // a PNG of the window after screenshot_after processed frames
  int screenshot_after = 10;
  double progress = 2;
};

// The clean plates must be of the cameras filmed: the same names, in the same order, of the same sizes.
// `filmed` names what is filmed in full (the played session's folder, the rig file), `short_name`
// briefly ("the played session", "the rig").
void CheckSameRig(const Rig& rig, const std::string& filmed, const std::string& short_name, const Session& plates) {
  const auto& a = rig.cameras;
  const auto& b = plates.rig().cameras;
  std::string differs;
  if (a.size() != b.size())
    differs = "it has " + std::to_string(b.size()) + " cameras, " + short_name + " " + std::to_string(a.size());
  for (std::size_t i = 0; differs.empty() && i < a.size(); ++i) {
    if (a[i].name != b[i].name)
      differs = "its camera " + std::to_string(i + 1) + " is " + b[i].name + ", that of " + short_name + " " + a[i].name;
    else if (a[i].width != b[i].width || a[i].height != b[i].height)
      differs = "its camera " + b[i].name + " is " + std::to_string(b[i].width) + "x" + std::to_string(b[i].height) +
                ", that of " + short_name + " " + std::to_string(a[i].width) + "x" + std::to_string(a[i].height);
  }
  if (!differs.empty())
    throw InputError("live: the clean-plate session " + plates.dir() + " was filmed with another rig than " + filmed +
                     " (" + differs + "); use clean plates of the same rig.");
}

// --rig: keying the rig's cameras needs an image of the empty studio from every one of them.
void CheckCleanPlates(const Session& plates) {
  std::string without, looked;
  for (int c = 0; c < plates.rig().CameraCount(); ++c) {
    if (plates.CleanPlateCount(c) > 0) continue;
    without += (without.empty() ? "" : ", ") + plates.rig().cameras[std::size_t(c)].name;
    if (looked.empty()) looked = plates.CleanPlatePath(c, 0);
  }
  if (!without.empty())
    throw InputError("live: the clean-plate session " + plates.dir() + " has no clean plate of camera(s) " + without +
                     " (looked for " + looked + " and the like); record the empty studio with the same rig "
                     "(hullcap record --kind clean_plate, then record to-session) and give that session.");
}

using Seconds = std::chrono::duration<double>;
live::LiveClock::duration Ticks(double seconds) {
  return std::chrono::duration_cast<live::LiveClock::duration>(Seconds(seconds));
}

// Progress lines every few seconds while the source runs (from the source's own thread).
class Progress {
 public:
  Progress(const live::LivePipeline& pipeline, double every)
      : pipeline_(pipeline), every_(every), start_(live::LiveClock::now()), next_(start_ + Ticks(every)) {}
  void Tick() {
    if (every_ <= 0 || live::LiveClock::now() < next_) return;
    const live::LiveResult r = pipeline_.Snapshot();
    std::printf("  %5.1f s: %d in, %d processed (%d flagged), %d dropped, %.1f fps, latency p95 %.0f ms\n",
                Seconds(live::LiveClock::now() - start_).count(), r.frames_in, r.frames_processed, r.frames_flagged,
                r.frames_dropped, r.fps, r.latency_ms.p95);
    std::fflush(stdout);
    next_ += Ticks(every_);
  }

 private:
  const live::LivePipeline& pipeline_;
  double every_;
  live::LiveClock::time_point start_, next_;
};


// --simulated: a short take rendered by the simulator (frames/ and clean_plate/, no ground truth).
std::string RenderTake(const LiveCommand& c, double fps, const std::string& dir) {
  sim::SimulateOptions o;
  o.out_dir = dir;
  o.rig = SimulationRig(c.rig_file, "--rig");
  o.motion = sim::Motion::kGestures;
  o.frame_count = c.sim_frames;
  o.fps = fps;
  o.clean_plate_frames = 10;
  o.truth_voxel_size = 0;
  o.write_true_silhouettes = false;
  if (const std::string err = o.Check(); !err.empty()) throw InputError("live --simulated: " + err);
  std::cout << "live: rendering " << c.sim_frames << " frames of the simulated studio (" << o.rig.CameraCount()
            << " cameras " << o.rig.cameras[0].width << "x" << o.rig.cameras[0].height << ") into " << dir << " ..."
            << std::endl;
  sim::Simulate(o);
  return dir;
}

// The cameras a run films with: the rendered take through the in-process fake cameras (--simulated)
// or the rig's own cameras (--rig), opened as `hullcap record` opens them, and how their framesets
// are numbered.
struct LiveCameras {
  capture::RigCamerasOptions open;  // after_loss and on_camera_lost are set by the source
  capture::CameraLostPolicy on_camera_lost = capture::CameraLostPolicy::kContinue;
  std::string what;     // for the operator: "the fake cameras", "the 4 cameras of the rig rigs/studio4.json"
  int first_frame = 0;  // the frame number of frameset 0
  int loop_frames = 0;  // > 0: a take of that many frames shown in a loop (its frame numbers repeat)
  int FrameOf(std::int64_t seq) const {
    return first_frame + int(loop_frames > 0 ? seq % loop_frames : seq);
  }
};

// What the cameras did: their figures for --stats, and why the take stopped early ("" = it did not).
struct CamerasOutcome {
  capture::CaptureStats stats;
  std::string stopped;
};

void PrintCameraNotes(const std::string& priority_note, const std::vector<capture::FeatureReport>& configuration) {
  if (!priority_note.empty()) std::cout << "note: " << priority_note << "\n";
  for (const capture::FeatureReport& f : configuration)
    if (!f.note.empty()) std::cout << "note: " << f.Describe() << "\n";
}

// The cameras streaming through the studio's acquisition code (streams, frameset assembly); each
// frameset converted to BGR (demosaiced as `hullcap record` does) and handed in on the cameras'
// delivery thread, only when the pipeline takes it. Its capture time is its arrival there. A lost
// camera's slots are missing from then on: the keyer flags them and the carver leaves the camera
// out; with CameraLostPolicy::kStop the run ends there instead.
CamerasOutcome StreamThroughCameras(const LiveCameras& cams, double duration, double progress_s,
                                    live::LivePipeline& pipeline, const std::atomic<bool>* stop) {
  const bool stop_on_loss = cams.on_camera_lost == capture::CameraLostPolicy::kStop;
  std::atomic<bool> lost{false};
  capture::RigCamerasOptions o = cams.open;
  o.after_loss = stop_on_loss ? "the live run stops here" : "the live run continues without it, its frames keyed as missing";
  o.on_camera_lost = [&lost](const capture::CameraLoss&) { lost = true; };
  std::cout << "live: opening " << cams.what << " ..." << std::endl;
  capture::RigCameras rig(o);
  capture::CameraArray& array = rig.array();
  PrintCameraNotes(rig.priority_note(), array.configuration());
  const std::vector<capture::CameraSpec>& specs = array.cameras();
  const capture::PixelFormat format = array.pixel_format();
  array.Start([&](const capture::FramesetView& v) {
    const auto arrived = live::LiveClock::now();  // the conversion below counts as latency
    // Converted only when the pipeline takes it (the buffers are valid during this call).
    pipeline.Push(
        [&] {
          Frameset fs;
          fs.frame = cams.FrameOf(v.seq);
          fs.cameras.resize(v.frames.size());
          for (std::size_t c = 0; c < v.frames.size(); ++c) {
            const capture::FrameView& f = v.frames[c];
            if (f.state != capture::SlotState::kFilled || !f.data) {
              fs.cameras[c].problem = specs[c].name + " delivered no frame for frameset " + std::to_string(v.seq) +
                                      " (" + capture::SlotStateName(f.state) + ")";
              continue;
            }
            capture::RawToBgr(f.data, specs[c].width, specs[c].height, format, fs.cameras[c].image);
          }
          return fs;
        },
        arrived);
  });
  Progress progress(pipeline, progress_s);
  const auto end = live::LiveClock::now() + Ticks(duration);
  while (live::LiveClock::now() < end && !(stop && stop->load()) && !(stop_on_loss && lost)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    progress.Tick();
  }
  array.Stop();
  const std::string error = array.sink_error();
  if (!error.empty()) throw std::runtime_error("live: handing framesets to the pipeline failed: " + error);
  CamerasOutcome out;
  out.stats = rig.Stats();
  std::cout << "cameras: " << out.stats.LiveLine() << std::endl;
  for (const capture::CameraLoss& l : out.stats.lost) std::cout << "  " << l.Sentence() << "\n";
  if (stop_on_loss && !out.stats.lost.empty()) out.stopped = "live: " + out.stats.lost.front().Sentence() + ".";
  return out;
}

// --record DIR: the same cameras through the studio's recorder, so the raw take is recorded whole
// (as `hullcap record` writes it) while its framesets, converted to BGR by the recorder's live hook,
// go through the pipeline. The hook takes the newest frameset: one arriving while it is still busy
// is skipped for the pipeline (never for the recording) and counted.
CamerasOutcome RecordThroughCameras(const LiveCameras& cams, const std::string& record_dir, double duration,
                                    double progress_s, live::LivePipeline& pipeline, const std::atomic<bool>* stop) {
  capture::RecordOptions ro;
  ro.out_dir = record_dir;
  ro.rig = cams.open.rig;
  ro.profile = cams.open.profile;
  ro.simulated = cams.open.simulated;
  ro.simulation = cams.open.simulation;
  ro.priority = cams.open.priority;
  ro.discovery_timeout_s = cams.open.discovery_timeout_s;
  ro.camera_lost_timeout_s = cams.open.camera_lost_timeout_s;
  ro.on_camera_lost = cams.on_camera_lost;
  ro.notice = cams.open.notice;
  ro.seconds = duration;
  ro.frame_offset = cams.first_frame;
  ro.stop = stop;  // a closed window stops the recording cleanly
  Progress progress(pipeline, progress_s);
  ro.live_hook = [&](const capture::LiveFrameset& lf) {
    Frameset fs;
    fs.frame = cams.FrameOf(lf.seq);
    fs.cameras.resize(lf.images.size());
    for (std::size_t c = 0; c < lf.images.size(); ++c) {
      fs.cameras[c].image = lf.images[c];
      if (lf.images[c].empty()) fs.cameras[c].problem = lf.cameras[c] + " delivered no frame for frameset " + std::to_string(lf.seq);
    }
    pipeline.Push(std::move(fs), live::LiveClock::now());
    progress.Tick();
  };
  std::cout << "live: opening " << cams.what << " and recording to " << record_dir << " ..." << std::endl;
  const capture::RecordResult r = capture::Record(ro);
  PrintCameraNotes(r.priority_note, r.configuration);
  std::cout << "  " << r.Summary() << "\n";
  if (r.live_skipped > 0)
    std::cout << "  the pipeline's hand-in was busy for " << r.live_skipped << " of " << (r.live_framesets + r.live_skipped)
              << " framesets (recorded, not handed in)\n";
  CamerasOutcome out;
  out.stats = r.stats;
  if (!r.ok()) out.stopped = "live: the recording '" + record_dir + "' stopped: " + r.message;
  return out;
}

void Run(const LiveCommand& c) {
  if (c.no_window && !c.screenshot.empty())
    throw InputError("live: --screenshot takes a picture of the live window; drop --no-window.");
  app::LiveWindowOptions wo;
  wo.screenshot = c.screenshot;
  wo.screenshot_after = c.screenshot_after;
  if (const std::string err = wo.Check(); !err.empty()) throw InputError("live: " + err);
  if (!c.no_window) {
    // A screenshot for automation may be taken on a private Xvfb; an operator's window needs a desktop.
    const char* display = std::getenv("DISPLAY");
    if (!display || !*display) {
      if (c.screenshot.empty())
        throw InputError("live: no X display is set (DISPLAY) for the live window; run it on the studio's desktop, "
                         "or headless with --no-window.");
      report::EnsureDisplay();
    }
  }
  const bool from_rig = !c.simulated && !c.rig_file.empty();  // with --simulated, --rig is the rig rendered
  const bool from_cameras = c.simulated || from_rig;
  if (int(!c.play.empty()) + int(c.simulated) + int(from_rig) != 1)
    throw InputError("live: give one source: --play SESSION, --simulated or --rig RIG (the rig's cameras).");
  if (!c.record.empty() && !from_cameras)
    throw InputError("live: --record records the cameras' take; with --play the take is recorded already (use --rig or "
                     "--simulated).");
  if (!c.profile.empty() && !from_rig)
    throw InputError("live: --profile configures the rig's cameras; it goes with --rig RIG (without --simulated).");
  if (from_rig && c.clean_plate.empty())
    throw InputError("live: --rig films the rig's cameras; give --clean-plate SESSION, a session filmed with the same rig "
                     "whose clean_plate/ shows the empty studio.");
  if (!c.record.empty() && std::filesystem::exists(c.record))
    throw InputError("live: the recording folder '" + c.record + "' exists already; choose a new one.");
  if (!std::filesystem::is_regular_file(c.template_path))
    throw InputError("live: the template file '" + c.template_path + "' does not exist (make one with 'hullcap scan').");
  if (!(c.duration > 0)) throw InputError("live: --duration must be more than 0 seconds.");
  if (c.preload < 1) throw InputError("live: --preload must be at least 1 frame.");
  if (c.fps < 0) throw InputError("live: --fps must be 0 (the session's) or more.");
  if (c.sim_frames < 1) throw InputError("live: --sim-frames must be at least 1.");
  LiveCameras cams;
  if (!capture::ParseStreamPriority(c.priority, &cams.open.priority))
    throw InputError("live: --priority must be realtime, high or normal.");
  if (!capture::ParseCameraLostPolicy(c.on_camera_lost, &cams.on_camera_lost))
    throw InputError("live: --on-camera-lost must be continue or stop.");
  if (!(c.camera_lost_after > 0)) throw InputError("live: --camera-lost-after must be more than 0 seconds.");
  cams.open.camera_lost_timeout_s = c.camera_lost_after;
  // Told the moment it happens, as `hullcap record` tells it, not only in the figures.
  cams.open.notice = [](const std::string& m) { std::fprintf(stderr, "WARNING: %s\n", m.c_str()); };

  // The session the stages are built from: the played one, the simulated take (rendered first), or
  // for the rig's cameras one of the rig alone.
  std::string session_dir = c.play;
  struct RemoveAfter {
    std::string dir;
    ~RemoveAfter() {
      std::error_code ec;
      if (!dir.empty()) std::filesystem::remove_all(dir, ec);
    }
  } temporary;
  if (c.simulated) {
    const double fps = c.fps > 0 ? c.fps : 30.0;
    if (c.sim_out.empty()) {
      temporary.dir = (std::filesystem::temp_directory_path() / ("hullcap_live_take_" + std::to_string(::getpid()))).string();
      std::filesystem::remove_all(temporary.dir);
    } else if (std::filesystem::exists(c.sim_out) && !std::filesystem::is_empty(c.sim_out)) {
      throw InputError("live: the folder '" + c.sim_out + "' for the simulated take is not empty; choose another --sim-out.");
    }
    session_dir = RenderTake(c, fps, c.sim_out.empty() ? temporary.dir : c.sim_out);
    const capture::SessionPlayback play = capture::PlaySession(session_dir);
    cams.open.rig = play.session->rig();
    cams.open.profile.pixel_format = capture::PixelFormat::kRGB8;  // lossless: the keyer sees the renders
    cams.open.profile.frame_rate = fps;
    cams.open.simulated = true;
    cams.open.simulation = play.studio;  // prepared: the stream threads only copy
    // The fake cameras' threads share the cores with the stages at their priority; the recorder's
    // threads ask for real time as `hullcap record`'s do.
    cams.open.priority = c.record.empty() ? capture::StreamPriority::kNormal : capture::StreamPriority::kRealtime;
    cams.what = "the fake cameras";
    cams.first_frame = play.first_frame;
    cams.loop_frames = std::max(1, play.frame_count);
  }
  if (from_rig) {
    const std::string rig_path = ResolveRigFile(c.rig_file, "--rig");
    const Rig rig = LoadRig(rig_path);
    for (const Camera& cam : rig.cameras)
      if (cam.serial.empty())
        throw InputError("live: camera " + cam.name + " of the rig " + rig_path + " has no serial; give every camera "
                         "the serial of its device ('hullcap devices' lists the cameras on the network).");
    capture::CaptureProfile profile;
    if (!c.profile.empty()) profile = capture::LoadCaptureProfile(c.profile);
    if (c.fps > 0) profile.frame_rate = c.fps;
    if (const std::string e = profile.Check(); !e.empty()) throw InputError("live: the capture profile: " + e);
    if (const std::string e = profile.CheckAgainstRig(rig); !e.empty()) throw InputError("live: " + e);
    cams.open.rig = rig;
    cams.open.profile = profile;
    cams.what = "the " + std::to_string(rig.CameraCount()) + " cameras of the rig " + rig_path;
    // The stages are built from a session: here one of the rig alone (no frames on disk), so
    // carving uses the rig file's calibration.
    temporary.dir = (std::filesystem::temp_directory_path() / ("hullcap_live_rig_" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(temporary.dir);
    SessionInfo info;
    info.fps = profile.frame_rate;
    info.frame_count = 1;
    const SessionWriter rig_session(temporary.dir, info, rig);
    session_dir = temporary.dir;
  }
  auto played = std::make_shared<const Session>(Session::Open(session_dir));
  auto plates = c.clean_plate.empty() ? played : std::make_shared<const Session>(Session::Open(c.clean_plate));
  CheckSameRig(played->rig(), from_rig ? "the rig " + c.rig_file : played->dir(),
               from_rig ? "the rig" : "the played session", *plates);
  if (from_rig) CheckCleanPlates(*plates);
  const double fps = c.fps > 0 ? c.fps : played->info().fps;

  live::LiveOptions lo;
  lo.input_capacity = c.queue;
  lo.max_in_flight = c.in_flight;
  lo.when_full = c.wait ? live::WhenFull::kWait : live::WhenFull::kDrop;
  lo.from_previous = !c.from_template;
  lo.keep_images = !c.no_window;  // the window's camera grid
  if (const std::string err = lo.Check(); !err.empty()) throw InputError("live: " + err);

  std::cout << "live: building the keyer models from the clean plates of " << plates->dir() << " ..." << std::endl;
  keying::KeySessionOptions ko;
  ko.write_masks = false;
  ko.preview_count = 0;
  // The keyer's warnings (a camera without a frame, ...), the first few: at 30 fps they would flood.
  auto warnings = std::make_shared<std::atomic<int>>(0);
  const auto warn = [warnings](const std::string& w) {
    const int n = ++*warnings;
    if (n <= 10) std::cerr << "  key: " << w << "\n";
    if (n == 10) std::cerr << "  key: (further keyer warnings are not shown)\n";
  };
  auto key = std::make_shared<const keying::KeyStage>(plates, ko, nullptr, warn, StageIo::kMemory);
  SessionCarveOptions co;
  co.carve.voxel_size = c.voxel;
  co.carve.mesh = false;  // the tracker takes the surface points; a mesh is for files and windows
  co.write_ply = co.write_obj = false;
  if (const std::string err = co.Check(); !err.empty()) throw InputError("live: " + err);
  auto carve = std::make_shared<const CarveStage>(played, co, StageIo::kMemory);
  TrackOptions track_options;
  track_options.fit.start_pose_first = !c.full_search;
  auto track = std::make_shared<const TrackStage>(played, c.template_path, track_options, StageIo::kMemory);

  std::vector<Frameset> frames;
  if (!from_cameras) {
    std::cout << "live: reading up to " << c.preload << " frames of " << played->dir() << " into memory ..." << std::endl;
    frames = live::PreloadFramesets(*played, c.preload);
  }
  std::cout << "live: "
            << (c.simulated ? "streaming the take through the fake cameras"
                            : from_rig ? "filming with the rig's cameras" : "playing the frames in a loop")
            << " at " << fps << " fps for " << c.duration << " s, " << played->rig().cameras.size() << " cameras, "
            << c.voxel * 100 << " cm voxels, "
            << (lo.when_full == live::WhenFull::kDrop ? "dropping framesets when behind" : "waiting when behind")
            << std::endl;

  // Every pose as it is ready, to Blender's live link or any client (the track thread calls it).
  std::unique_ptr<stream::SkeletonStreamRig> stream_rig;
  std::unique_ptr<stream::SkeletonStreamSender> sender;
  std::unique_ptr<stream::OscSkeletonSender> osc;
  live::LiveFrameCallback send;
  if (c.stream || !c.stream_to.empty() || !c.osc_to.empty()) {
    if (const std::string e = c.stream_rig.Check(); !e.empty()) throw InputError("live: " + e);
    stream_rig = std::make_unique<stream::SkeletonStreamRig>(track->model().kinematics(), fps, c.stream_rig);
    if (c.stream || !c.stream_to.empty()) {
      stream::SenderOptions so;
      if (!c.stream_to.empty()) stream::ParseStreamTarget(c.stream_to, &so);
      sender = std::make_unique<stream::SkeletonStreamSender>(so, stream_rig->description());
      std::cout << "live: streaming the skeleton to " << sender->target() << " ("
                << stream_rig->description().joints.size() << " joints)" << std::endl;
    }
    if (!c.osc_to.empty()) {
      stream::SenderOptions oo;
      stream::ParseStreamTarget(c.osc_to, &oo, "--osc-to");
      osc = std::make_unique<stream::OscSkeletonSender>(oo, stream_rig->description());
      std::cout << "live: sending the skeleton as OSC to " << osc->target() << std::endl;
    }
    send = [&stream_rig, &sender, &osc](const live::LiveFrame& f) {
      // The capture time on this machine's monotonic clock, as the pipeline measured it.
      const std::int64_t ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(f.captured.time_since_epoch()).count();
      const stream::SkeletonFrame frame = stream_rig->Frame(f.frame, ns, f.pose.fit);
      if (sender) sender->Send(frame);
      if (osc) osc->Send(frame);
    };
  }
  // The window takes the newest frame from the track thread (cheap copies, shared images; it never
  // waits for the window) and draws it on the main thread.
  std::unique_ptr<app::LiveWindow> window;
  if (!c.no_window) window = std::make_unique<app::LiveWindow>(played->rig().capture_volume, wo);
  const KinematicModel& kinematics = track->model().kinematics();
  const live::LiveFrameCallback on_frame = [&send, &window, &kinematics](const live::LiveFrame& f) {
    if (send) send(f);
    if (window) window->Offer(app::MakeLiveViewFrame(f, kinematics));
  };
  live::LivePipeline pipeline(key, carve, track, lo, on_frame);
  CamerasOutcome cameras_did;
  const auto run_source = [&](const std::atomic<bool>* stop) {
    if (from_cameras && !c.record.empty()) {
      cameras_did = RecordThroughCameras(cams, c.record, c.duration, c.progress, pipeline, stop);
    } else if (from_cameras) {
      cameras_did = StreamThroughCameras(cams, c.duration, c.progress, pipeline, stop);
    } else {
      Progress progress(pipeline, c.progress);
      live::PlayFramesets(frames, fps, c.duration, pipeline, [&progress] { progress.Tick(); }, stop);
    }
  };
  if (!window) {
    run_source(nullptr);
  } else {
    // The source on its own thread, the window's event loop here; either ending stops the other.
    std::atomic<bool> stop{false}, source_done{false};
    std::exception_ptr source_error;
    std::thread source([&] {
      try {
        run_source(&stop);
      } catch (...) {
        source_error = std::current_exception();
      }
      source_done = true;
    });
    struct JoinSource {
      std::atomic<bool>& stop;
      std::thread& source;
      ~JoinSource() {
        stop = true;
        if (source.joinable()) source.join();
      }
    } join{stop, source};
    // The window stays until the frames in flight when the source ended are drawn too.
    const auto finished = [&pipeline, &source_done] {
      if (!source_done) return false;
      const live::LiveResult r = pipeline.Snapshot();
      return r.frames_in == r.frames_processed + r.frames_dropped;
    };
    const app::LiveWindow::End end = window->Run([&pipeline] { return pipeline.Snapshot(); }, finished);
    if (end == app::LiveWindow::End::kClosed) std::cout << "live: the window was closed; stopping the run." << std::endl;
    stop = true;
    source.join();
    if (source_error) std::rethrow_exception(source_error);
    std::cout << window->Summary() << std::endl;
    if (!window->screenshot_written().empty())
      std::cout << "wrote " << window->screenshot_written() << " (and " << window->screenshot_written() << ".json)"
                << std::endl;
    else if (!c.screenshot.empty())
      std::cout << "live: no screenshot: fewer than " << c.screenshot_after << " frames were processed before the run ended"
                << std::endl;
  }
  const live::LiveResult r = pipeline.Finish();
  std::cout << r.Summary() << std::endl;
  if (sender) {
    const stream::SenderStats& s = sender->stats();
    std::cout << "streamed " << s.frames << " frames and " << s.descriptions << " descriptions to " << sender->target()
              << " (" << s.dropped << " dropped, " << s.failed << " refused"
              << (s.last_error.empty() ? std::string() : ": " + s.last_error) << ")" << std::endl;
  }
  if (osc) {
    const stream::OscSenderStats& o = osc->stats();
    std::cout << "OSC: " << o.frames << " frames in " << o.datagrams << " bundles to " << osc->target() << " (" << o.failed
              << " refused" << (o.last_error.empty() ? std::string() : ": " + o.last_error) << ")" << std::endl;
  }
  if (*warnings > 10) std::cout << "keyer warnings: " << *warnings << std::endl;
  if (!c.stats.empty()) {
    nlohmann::json j = nlohmann::json::parse(r.ToJson());
    if (from_cameras) {
      // The cameras' own figures (as a recording's stats.json has them) and the cameras lost.
      j["capture"] = nlohmann::json::parse(cameras_did.stats.ToJson());
      j["cameras_lost"] = cameras_did.stats.lost.size();
    }
    WriteFileAtomically(c.stats, j.dump(2) + "\n");
    std::cout << "wrote " << c.stats << std::endl;
  }
  // The figures of what ran are out; the run still failed the operator.
  if (!cameras_did.stopped.empty()) throw InputError(cameras_did.stopped);
}

void AddLiveCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "live",
      "Run framesets through key, carve and track in memory, pipelined, showing hull, skeleton, camera images and "
      "counters in a live window (or headless: --no-window), and report throughput and latency");
  auto c = std::make_shared<LiveCommand>();
  cmd->add_option("--play", c->play,
                  "Session folder to play as if live: its frames are read into memory first (PNG decoding is not "
                  "part of the live budget), then handed in a loop at the session's frame rate, paced by the wall clock");
  cmd->add_flag("--simulated", c->simulated,
                "Render a short simulated take first (gestures, no ground truth), then stream it through in-process "
                "Aravis fake cameras, as the studio's cameras would deliver it");
  cmd->add_option("--rig", c->rig_file,
                  "The rig's cameras (by serial) as the source, as 'hullcap record --rig' opens them (file or preset); "
                  "with --simulated: the rig to render with (default the 16-camera 640x480 ring)");
  cmd->add_option("--profile", c->profile, "--rig: capture profile JSON (pixel format, exposure, trigger, ...)");
  cmd->add_option("--priority", c->priority, "--rig: stream thread priority: realtime, high or normal")
      ->capture_default_str();
  cmd->add_option("--on-camera-lost", c->on_camera_lost,
                  "When a camera stops delivering mid-run: continue (without it, its frames keyed as missing) or stop")
      ->capture_default_str();
  cmd->add_option("--camera-lost-after", c->camera_lost_after,
                  "Seconds of silence (while the other cameras deliver) after which a camera is lost")
      ->capture_default_str();
  cmd->add_option("--sim-frames", c->sim_frames, "--simulated: frames rendered and looped by the cameras")
      ->capture_default_str();
  cmd->add_option("--sim-out", c->sim_out, "--simulated: keep the rendered take in this (new) folder");
  cmd->add_option("--template", c->template_path, "Body template file (from 'hullcap scan')")->required();
  cmd->add_option("--clean-plate", c->clean_plate,
                  "Session whose clean plates build the keyer models: its clean_plate/, or the frames of a clean_plate "
                  "session (default: the played session's own; --rig: a session filmed with the same rig, required)");
  cmd->add_option("--voxel", c->voxel, "Voxel edge in metres")->capture_default_str();
  cmd->add_option("--duration", c->duration, "Seconds to run the source for")->capture_default_str();
  cmd->add_option("--fps", c->fps,
                  "Frame rate of the playback (default: the session's; --simulated: 30; --rig: overrides the profile's)");
  cmd->add_option("--preload", c->preload, "Frames of the played session read into memory and looped (16 cameras 640x480: about 15 MB a frame)")
      ->capture_default_str();
  cmd->add_option("--queue", c->queue,
                  "Framesets that may wait at the entrance; one arriving when it is full is dropped whole")
      ->capture_default_str();
  cmd->add_option("--in-flight", c->in_flight,
                  "Frames in the pipeline at most (waiting or in a stage); one more arriving is dropped whole")
      ->capture_default_str();
  cmd->add_flag("--wait", c->wait, "Wait for room at the entrance instead of dropping (every frame is processed)");
  cmd->add_flag("--from-template", c->from_template,
                "Fit every frame from the template alone (default: from the last good pose)");
  cmd->add_flag("--full-search", c->full_search,
                "Rank every root start on every frame (slower; by default the last good pose's root is tried first)");
  cmd->add_option("--stats", c->stats, "Write the figures as JSON to this file (docs/live.md)");
  cmd->add_option("--record", c->record,
                  "--rig, --simulated: also record the raw take into this (new) recording folder, as 'hullcap record' does");
  cmd->add_flag("--stream", c->stream, "Send every pose as a skeleton stream to 127.0.0.1:14747 (docs/streaming.md)");
  cmd->add_option("--stream-to", c->stream_to, "Send the skeleton stream to HOST:PORT (implies --stream)");
  cmd->add_option("--osc-to", c->osc_to,
                  "Also send every pose as OSC bundles to HOST:PORT (e.g. 127.0.0.1:9000; docs/streaming.md, \"OSC\")");
  cmd->add_option("--stream-names", c->stream_rig.names, "Streamed joint names: hullcap, mixamo, humanik or unreal")
      ->capture_default_str();
  cmd->add_option("--stream-rest", c->stream_rig.rest, "Rest pose of the streamed armature: tpose, apose or scan")
      ->capture_default_str();
  cmd->add_flag("--no-window", c->no_window, "Run headless: no live window (no X display needed)");
  cmd->add_option("--screenshot", c->screenshot,
                  "Write a PNG of the live window (and FILE.json describing it) once --screenshot-after frames "
                  "were processed, then keep running; without a DISPLAY a private Xvfb is started");
  cmd->add_option("--screenshot-after", c->screenshot_after, "Processed frames before the --screenshot is taken")
      ->capture_default_str();
  cmd->add_option("--progress", c->progress, "Seconds between progress lines (0 = none)")->capture_default_str();
  cmd->callback([c] { Run(*c); });
}

}  // namespace

HULLCAP_COMMAND(live, AddLiveCommand);

}  // namespace hullcap::app
