#include "studio_app/app_demo.h"

#include "capture/keying/key_stage.h"
#include "carve/carve_stage.h"
#include "icp/track_stage.h"
#include "live/live_pipeline.h"
#include "live/session_player.h"

#include "capture/keying/key_session.h"
#include "capture/recorder.h"
#include "capture/recording_convert.h"
#include "capture/recording_reader.h"
#include "capture/session_playback.h"
#include "carve/session_carver.h"
#include "icp/track_session.h"
#include "icp/tracking_accuracy.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "sim/motion.h"
#include "sim/simulate.h"
#include "sim/studio_renderer.h"
#include "skeleton/scan/scan_session.h"
#include "skeleton/template_io.h"
#include "studio_app/app_progress.h"
#include "studio_app/app_motion_export.h"
#include "studio_app/app_session_report.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

namespace hullcap::app {
namespace fs = std::filesystem;

std::string DemoOptions::Check() const {
  if (out_dir.empty()) return "out_dir must name a folder";
  if (performance_frames < 10) return "performance_frames must be at least 10";
  if (scan_frames < 1) return "scan_frames must be at least 1";
  if (clean_plate_frames < 20) return "clean_plate_frames must be at least 20 (the clean-plate model needs them)";
  if (!(height >= 1.5 && height <= 2.0)) return "height must be within 1.50 .. 2.00 m";
  if (!(build >= 0 && build <= 1)) return "build must be within 0 .. 1";
  if (!(live_seconds >= 0 && live_seconds <= 3600)) return "live_seconds must be within 0 .. 3600";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void Stage(const std::string& title) { std::cout << "\n== " << title << "\n" << std::flush; }

struct Take {
  std::string truth_dir;    // simulator output with ground truth
  std::string session_dir;  // the studio's session (recorded through Aravis, or the renders)
  int frames = 0;
};

// Records `n` framesets of `studio` through sixteen in-process Aravis fake cameras (the real
// acquisition code: streaming, frameset assembly, crash-safe recording) and converts the recording to
// a session. Frameset seq k shows the provider's frame k and becomes session frame first_frame + k.
void RecordThroughAravis(const Rig& rig, const capture::SimulatedStudioOptions& studio, int n, int first_frame,
                         const std::string& recording_dir, const std::string& session_dir, const std::string& kind) {
  capture::RecordOptions ro;
  ro.out_dir = recording_dir;
  ro.rig = rig;
  ro.profile.pixel_format = capture::PixelFormat::kRGB8;  // lossless: the session equals the renders
  ro.profile.frame_rate = 30.0;
  ro.simulated = true;
  ro.simulation = studio;
  ro.simulation.prepared_frames = n;
  ProgressBar prep("prepare");
  ro.simulation.progress = [&](int d, int t) { prep.Update(d, t); };
  ro.seconds = 0;
  ro.last_seq = n - 1;  // play the take once
  ro.frame_offset = first_frame;
  ro.kind = kind;
  const capture::RecordResult r = capture::Record(ro);
  prep.Finish();
  std::cout << "  " << r.Summary() << "\n";
  if (!r.ok()) throw InputError("recording '" + recording_dir + "' failed: " + r.message);
  const capture::Recording rec = capture::Recording::Open(recording_dir);
  capture::SessionExportOptions eo;
  eo.session_dir = session_dir;
  eo.kind = kind;
  ProgressBar conv("convert");
  eo.progress = [&](int d, int t) { conv.Update(d, t); };
  const capture::SessionExportResult ex = capture::ExportSession(rec, eo);
  conv.Finish();
  std::cout << "  " << ex.Summary() << "\n";
}

// A simulated take filmed by the fake cameras: the session keeps the take's frame indices, so the
// simulator's ground truth applies to it unchanged.
void RecordTake(const Rig& rig, const std::string& truth_dir, const std::string& recording_dir,
                const std::string& session_dir) {
  const capture::SessionPlayback play = capture::PlaySession(truth_dir);
  RecordThroughAravis(rig, play.studio, play.frame_count, play.first_frame, recording_dir, session_dir,
                      ToString(play.session->info().kind));
  const fs::path truth = fs::path(truth_dir) / "ground_truth";
  if (fs::exists(truth))
    fs::copy(truth, fs::path(session_dir) / "ground_truth", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
}

void CopyCleanPlate(const std::string& clean_session, const std::string& session) {
  const Session clean = Session::Open(clean_session);
  for (int c = 0; c < clean.rig().CameraCount(); ++c) {
    const fs::path dir = fs::path(session) / "clean_plate" / clean.rig().cameras[c].name;
    fs::create_directories(dir);
    for (int f = clean.first_frame(), k = 0; f < clean.end_frame(); ++f, ++k)
      if (fs::exists(clean.FramePath(c, f)))
        fs::copy_file(clean.FramePath(c, f), dir / (FrameName(k) + "." + clean.info().image_format),
                      fs::copy_options::overwrite_existing);
  }
}

}  // namespace

int RunDemo(const DemoOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("demo options: " + err);
  const auto t0 = Clock::now();
  const fs::path out = fs::absolute(o.out_dir);
  fs::remove_all(out);
  fs::create_directories(out);
  {
    nlohmann::ordered_json used;
    used["format"] = "hullcap-demo-options/1";
    used["performance_frames"] = o.performance_frames;
    used["scan_frames"] = o.scan_frames;
    used["clean_plate_frames"] = o.clean_plate_frames;
    used["motion"] = o.motion;
    used["height"] = o.height;
    used["build"] = o.build;
    used["seed"] = o.seed;
    used["aravis"] = o.aravis;
    used["report"] = o.report;
    WriteFileAtomically((out / "demo_options.json").string(), used.dump(2) + "\n");
  }
  std::cout << "hullcap demo: the simulated 16-camera studio, end to end, into " << out.string() << "\n";

  RingRigOptions rig_options;
  rig_options.width = 640;
  rig_options.height = 480;
  rig_options.name = "studio16_640x480";
  const Rig rig = MakeRingRig(rig_options);
  SaveRig(rig, (out / "rig.json").string());

  sim::PerformerOptions performer;
  performer.height = o.height;
  performer.build = o.build;
  performer.seed = o.seed;
  const sim::Motion motion = sim::ParseMotion(o.motion);

  // 1. The simulated takes (with ground truth).
  Stage("1/8 simulate: performer, scan pose and " + o.motion + " rendered through the rig");
  auto simulate = [&](const std::string& name, sim::Motion m, int frames, double truth_voxel) {
    sim::SimulateOptions so;
    so.out_dir = (out / "truth" / name).string();
    so.rig = rig;
    so.performer = performer;
    so.motion = m;
    so.frame_count = frames;
    so.clean_plate_frames = 0;
    so.seed = o.seed;
    so.truth_voxel_size = truth_voxel;
    ProgressBar bar(name);
    const sim::SimulateResult r = sim::Simulate(so, [&](int d, int t) { bar.Update(d, t); });
    bar.Finish();
    std::printf("  %s: %d framesets in %.1f s -> %s\n", name.c_str(), r.frames_written, r.seconds, so.out_dir.c_str());
    return so.out_dir;
  };
  const auto t_sim = Clock::now();
  Take scan{simulate("scan", sim::Motion::kScanPose, o.scan_frames, 0.005), (out / "sessions" / "scan").string(),
            o.scan_frames};
  Take perf{simulate("performance", motion, o.performance_frames, 0.01), (out / "sessions" / "performance").string(),
            o.performance_frames};
  const double sim_seconds = Since(t_sim);

  // 2. Recording through Aravis fake cameras: clean plate, scan, performance.
  Stage(std::string("2/8 record: ") + (o.aravis ? "16 Aravis fake cameras, real acquisition code" : "renders used directly"));
  const auto t_rec = Clock::now();
  const sim::StudioRenderer studio(rig, sim::StudioOptions{});
  const std::string clean_session = (out / "sessions" / "clean_plate").string();
  if (o.aravis) {
    std::cout << "  clean plate (" << o.clean_plate_frames << " framesets of the empty studio)\n";
    capture::SimulatedStudioOptions empty;
    empty.provider = [&](int camera, std::uint64_t seq, cv::Mat& img) { img = studio.RenderCleanPlate(camera, 7919 * (seq + 1)); };
    RecordThroughAravis(rig, empty, o.clean_plate_frames, 0, (out / "recordings" / "clean_plate").string(), clean_session,
                        "clean_plate");
    for (Take* take : {&scan, &perf}) {
      const std::string name = fs::path(take->session_dir).filename().string();
      std::cout << "  " << name << " (" << take->frames << " framesets)\n";
      RecordTake(rig, take->truth_dir, (out / "recordings" / name).string(), take->session_dir);
    }
  } else {
    SessionInfo info;
    info.kind = SessionKind::kCleanPlate;
    info.frame_count = o.clean_plate_frames;
    SessionWriter w(clean_session, info, rig);
    for (int k = 0; k < o.clean_plate_frames; ++k)
      for (int c = 0; c < rig.CameraCount(); ++c) w.WriteFrame(c, k, studio.RenderCleanPlate(c, 7919 * (k + 1)));
    w.Finish();
    for (Take* take : {&scan, &perf}) {
      fs::create_directories(fs::path(take->session_dir).parent_path());
      fs::copy(take->truth_dir, take->session_dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    }
  }
  CopyCleanPlate(clean_session, scan.session_dir);
  CopyCleanPlate(clean_session, perf.session_dir);
  const double rec_seconds = Since(t_rec);

  // 3. Keying.
  Stage("3/8 key: chroma key + clean-plate model, auto-tuned per camera");
  const auto t_key = Clock::now();
  std::map<std::string, keying::KeySessionResult> keyed;
  double perf_key_seconds = 0;
  for (const Take* take : {&scan, &perf}) {
    const auto t_take = Clock::now();
    const Session s = Session::Open(take->session_dir);
    keying::KeySessionOptions ko;
    ko.evaluate = true;
    ProgressBar bar("key");
    keying::KeySessionCallbacks cb;
    cb.progress = [&](int d, int t) { bar.Update(d, t); };
    int warnings = 0;
    cb.warning = [&](const std::string& w) {
      if (++warnings <= 5) std::cerr << "  warning: " << w << "\n";
    };
    const keying::KeySessionResult r = keying::KeySession(s, ko, cb);
    bar.Finish();
    std::cout << "  " << fs::path(take->session_dir).filename().string() << ": " << r.Summary() << "\n";
    keyed[take->session_dir] = r;
    if (take == &perf) perf_key_seconds = Since(t_take);
  }
  const double key_seconds = Since(t_key);

  // 4. Carving.
  Stage("4/8 carve: octree visual hull (scan 5 mm, performance 1 cm)");
  const auto t_carve = Clock::now();
  double perf_carve_seconds = 0;
  for (const Take* take : {&scan, &perf}) {
    const auto t_take = Clock::now();
    SessionCarveOptions co;
    co.carve.voxel_size = take == &scan ? 0.005 : 0.01;
    co.write_ply = true;  // meshes: the scan's goes into the template, the performance's into the report
    ProgressBar bar("carve");
    const SessionCarveResult r = CarveSession(take->session_dir, co, [&](int d, int t) { bar.Update(d, t); });
    bar.Finish();
    std::cout << "  " << fs::path(take->session_dir).filename().string() << ":\n" << r.Summary() << "\n";
    if (take == &perf) perf_carve_seconds = Since(t_take);
  }
  const double carve_seconds = Since(t_carve);

  // 5. Template from the scan.
  Stage("5/8 scan: personal body template from the scan hull");
  const auto t_scan = Clock::now();
  ScanSessionOptions so;
  const ScanSessionResult scan_result = BuildSessionTemplate(scan.session_dir, so);
  std::cout << scan_result.Summary() << "\n";
  if (!scan_result.ok()) {
    std::cerr << "hullcap demo: the scan could not be used: " << scan_result.build.reason << "\n";
    return 3;
  }
  const double scan_seconds = Since(t_scan);

  // 6. Tracking: every frame on its own against the template (no drift), in parallel.
  Stage("6/8 track: hierarchical rotation-only ICP, every frame against the template on its own");
  const auto t_track = Clock::now();
  TrackSessionResult tracked;
  {
    ProgressBar bar("track");
    tracked = TrackSession(perf.session_dir, scan_result.template_path, TrackOptions{},
                           [&](int d, int t) { bar.Update(d, t); });
    bar.Finish();
  }
  std::cout << tracked.Summary() << "\n";
  const double track_seconds = Since(t_track);

  // 7. Export for animation.
  Stage("7/8 export: BVH (Y up, centimetres), FBX and glTF avatar, C3D, TRC/MOT (OpenSim), CSV, JSON; raw and filtered");
  const auto t_export = Clock::now();
  const BodyTemplate body = LoadTemplate(scan_result.template_path);
  const Session perf_session = Session::Open(perf.session_dir);
  MotionExportOptions mo;
  mo.template_path = scan_result.template_path;
  mo.tracking_dir = tracked.out_dir;
  mo.out_dir = (fs::path(perf.session_dir) / "export").string();
  mo.formats.push_back("fbx");   // the rigged avatar (motion.fbx, motion.glb)
  mo.formats.push_back("gltf");
  mo.formats.insert(mo.formats.end(), {"c3d", "trc", "mot"});  // biomechanics, beside BVH, CSV, JSON
  mo.filter = true;  // motion_filtered.*: 6 Hz zero-phase Butterworth (docs/export.md)
  const MotionExportResult exported =
      ExportTrackedFrames(body.model, tracked.frames, perf_session.first_frame(), perf_session.info().frame_count,
                          perf_session.info().fps, mo.out_dir, mo, &body);
  std::cout << exported.Summary() << "\n";
  const double export_seconds = Since(t_export);

  // 8. Report.
  double report_seconds = 0;
  std::string report_path;
  if (o.report) {
    Stage("8/8 report: hull and fitted skeleton from several viewpoints, plots, statistics (VTK offscreen)");
    const auto t_report = Clock::now();
    const SessionReportResult rep = WriteSessionReport(perf.session_dir, SessionReportOptions{});
    std::cout << rep.Summary() << "\n";
    report_path = rep.index_html;
    report_seconds = Since(t_report);
  }

  // The same performance as the live studio runs it: its frames in memory through key, carve and
  // track, pipelined, at the rig's 30 fps, framesets dropped when the pipeline is behind.
  std::string live_summary;
  if (o.live_seconds > 0) {
    Stage("live: the performance's frames in memory through key, carve and track, pipelined, for " +
          std::to_string(int(std::lround(o.live_seconds))) + " s (docs/live.md)");
    auto played = std::make_shared<const Session>(Session::Open(perf.session_dir));
    auto key = std::make_shared<const keying::KeyStage>(played, keying::KeySessionOptions{}, nullptr, nullptr,
                                                        StageIo::kMemory);
    SessionCarveOptions lco;
    lco.carve.voxel_size = 0.01;
    lco.carve.mesh = false;
    lco.write_ply = lco.write_obj = false;
    auto carve = std::make_shared<const CarveStage>(played, lco, StageIo::kMemory);
    TrackOptions live_track;  // as hullcap live tracks
    live_track.fit.start_pose_first = true;
    auto track = std::make_shared<const TrackStage>(played, scan_result.template_path, live_track, StageIo::kMemory);
    const std::vector<Frameset> frames = live::PreloadFramesets(*played, 30);
    live::LivePipeline pipeline(key, carve, track, live::LiveOptions{});
    live::PlayFramesets(frames, played->info().fps, o.live_seconds, pipeline);
    const live::LiveResult lr = pipeline.Finish();
    std::cout << lr.Summary() << "\n";
    const std::string stats = (out / "live_stats.json").string();
    WriteFileAtomically(stats, lr.ToJson());
    char line[256];
    std::snprintf(line, sizeof line, "  live: %.1f fps, latency p50 %.0f ms, p95 %.0f ms, %d of %d framesets dropped (%s)\n",
                  lr.fps, lr.latency_ms.p50, lr.latency_ms.p95, lr.frames_dropped, lr.frames_in, stats.c_str());
    live_summary = line;
  }

  Stage("Summary");
  const int n = perf_session.info().frame_count;
  std::printf("  wall time: simulate %.1f s, record %.1f s, key %.1f s, carve %.1f s, scan %.1f s, track %.1f s, "
              "export %.1f s, report %.1f s\n",
              sim_seconds, rec_seconds, key_seconds, carve_seconds, scan_seconds, track_seconds, export_seconds,
              report_seconds);
  std::printf("  performance throughput (%d frames, 16 cameras 640x480, 1 cm voxels): key %.1f frames/s, "
              "carve %.1f frames/s (with meshes), track %.1f frames/s; all three %.1f frames/s\n"
              "  (keying includes its evaluation against the true silhouettes)\n",
              n, n / std::max(1e-9, perf_key_seconds), n / std::max(1e-9, perf_carve_seconds),
              n / std::max(1e-9, track_seconds), n / std::max(1e-9, perf_key_seconds + perf_carve_seconds + track_seconds));
  for (const auto& [dir, r] : keyed)
    if (r.evaluated)
      std::printf("  keying %-12s IoU %.4f  precision %.4f  recall %.4f (against the true silhouettes)\n",
                  fs::path(dir).filename().string().c_str(), r.evaluation_total.total.iou(),
                  r.evaluation_total.total.precision(), r.evaluation_total.total.recall());
  std::printf("  template: %s\n", scan_result.template_path.c_str());
  std::printf("  tracked frames: %d ok, %d poor, %d failed of %d\n", tracked.ok, tracked.poor, tracked.failed, n);
  const fs::path truth = fs::path(SessionLayout(perf.session_dir).TruthJoints());
  if (fs::exists(truth)) {
    const TrackingAccuracy acc = CompareWithTruth(body.model, tracked.frames, LoadTruthJoints(truth.string()));
    std::printf("  tracking accuracy against the simulator's ground truth:\n");
    std::istringstream lines(acc.Table());
    for (std::string l; std::getline(lines, l);) std::printf("    %s\n", l.c_str());
  }
  std::printf("  motion: %s/motion.bvh (and .fbx, .glb, .c3d, .trc, .mot, .json, joint_centres.csv, joint_angles.csv,"
              " fit.csv; filtered: motion_filtered.*)\n",
              mo.out_dir.c_str());
  if (!report_path.empty()) std::printf("  report: %s\n", report_path.c_str());
  std::printf("%s", live_summary.c_str());
  std::printf("  total %.1f s. Everything is under %s\n", Since(t0), out.string().c_str());
  return tracked.ok > 0 ? 0 : 4;
}

}  // namespace hullcap::app
