// hullcap import-video: one video file per camera into a session (capture/video_import.h), the way
// most people first try a capture studio (phones or webcams filming together):
//
//   hullcap import-video --rig rig.json --out take1 --videos videos/ --plate-from 0 --plate-to 2
//   hullcap import-video --rig rig.json --out take1 cam00.mp4 cam01.mp4 ... --plate-videos empty/
//   hullcap import-video --rig rig.json --out take1 --videos videos/ --offset cam03=2 --frames 60:360
//   hullcap import-video --rig rig.json --out take1 --videos videos/ --sync flash
#include "studio_app/commands.h"

#include "capture/video_import.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "studio_app/app_progress.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;

struct ImportVideoArgs {
  std::string rig;
  std::vector<std::string> files;
  std::vector<std::string> offsets;
  std::string frames;
  std::string sync = "index";
  bool quiet = false;
  capture::VideoImportOptions o;
};

void Run(ImportVideoArgs& a) {
  capture::VideoImportOptions o = a.o;
  o.videos = a.files;
  for (const std::string& s : a.offsets) capture::ParseVideoOffset(s, &o.offsets, "--offset");
  if (!a.frames.empty()) o.frames = capture::ParseVideoFrameRange(a.frames, "--frames");
  if (a.sync == "flash") {
    o.sync = capture::VideoSync::kFlash;
  } else if (a.sync != "index") {
    throw InputError("import-video: --sync must be index or flash, not '" + a.sync + "'");
  }
  if (const std::string err = o.Check(); !err.empty()) throw InputError("import-video: " + err);
  const Rig rig = LoadRig(a.rig);
  std::printf("import-video: %d cameras of rig '%s' into %s\n", rig.CameraCount(), rig.name.c_str(), o.out_dir.c_str());
  std::fflush(stdout);  // before the progress lines on stderr
  ProgressBar bar("frames", !a.quiet);
  o.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const capture::VideoImportResult r = capture::ImportVideos(rig, o);
  bar.Finish();
  for (const capture::VideoCameraImport& c : r.cameras) {
    std::printf("  %-10s %s (%s, %.3f fps, %d frames declared): offset %+d%s, %d frames, %d flagged, %d clean-plate\n",
                c.camera.c_str(), fs::path(c.file).filename().string().c_str(), c.codec.empty() ? "?" : c.codec.c_str(),
                c.fps, c.declared_frames, c.offset,
                c.flash_frame >= 0 ? (" (flash at video frame " + std::to_string(c.flash_frame) + ")").c_str() : "",
                c.frames_written, c.frames_flagged, c.plate_frames);
    for (const std::string& p : c.problems) std::printf("    flagged: %s\n", p.c_str());
  }
  for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf("%s\n", r.Summary().c_str());

  nlohmann::ordered_json used;
  used["command"] = "import-video";
  used["rig"] = a.rig;
  used["out"] = o.out_dir;
  nlohmann::ordered_json vids = nlohmann::ordered_json::array();
  for (const capture::VideoCameraImport& c : r.cameras) vids.push_back({{"camera", c.camera}, {"file", c.file}});
  used["videos"] = vids;
  used["kind"] = o.kind;
  used["frames"] = {{"first", r.first_video_frame}, {"count", r.frame_count}};
  used["number_from"] = r.first_frame;
  nlohmann::ordered_json offs = nlohmann::ordered_json::object();
  for (const capture::VideoCameraImport& c : r.cameras) offs[c.camera] = c.offset;
  used["offsets"] = offs;
  used["sync"] = a.sync;
  used["fps"] = r.fps;
  if (o.plate_from_s >= 0) {
    used["plate_from"] = o.plate_from_s;
    used["plate_to"] = o.plate_to_s;
  }
  if (!o.plate_videos_dir.empty()) used["plate_videos"] = o.plate_videos_dir;
  used["max_plate_frames"] = o.max_plate_frames;
  used["png_compression"] = o.writer.png_compression;
  WriteFileAtomically((fs::path(o.out_dir) / "import_video_options.json").string(), used.dump(2) + "\n");
}

void AddImportVideoCommand(CLI::App& app) {
  auto a = std::make_shared<ImportVideoArgs>();
  auto* cmd = app.add_subcommand("import-video", "Make a session from one video file per camera (FFmpeg)");
  cmd->add_option("--rig", a->rig, "Rig file (its cameras' names and image sizes; e.g. from `hullcap rig-import`)")
      ->required();
  cmd->add_option("--out", a->o.out_dir, "Session folder to create")->required();
  cmd->add_option("videos", a->files, "Video files, one per camera: in the rig's order, or each named after its camera");
  cmd->add_option("--videos", a->o.videos_dir, "Or: a folder with one video per camera, named <camera>.<ext>");
  cmd->add_option("--kind", a->o.kind, "Session kind: performance, scan or clean_plate")->capture_default_str();
  cmd->add_option("--frames", a->frames, "The take: video frames A:B (A up to, not including, B; A: to the end; default: all but the clean plate)");
  cmd->add_option("--number-from", a->o.number_from,
                  "Session index of the take's first frame (default: its frame number in the video)");
  cmd->add_option("--offset", a->offsets,
                  "camera=frames: session frame f is frame f+frames of that camera's video (negative: it started late)")
      ->delimiter(',');
  cmd->add_option("--sync", a->sync, "index (frame numbers, plus --offset) or flash (find a flash every camera sees)")
      ->capture_default_str();
  cmd->add_option("--flash-search", a->o.flash.search_seconds, "Seconds at the start of each video searched for the flash")
      ->capture_default_str();
  cmd->add_option("--flash-jump", a->o.flash.min_jump, "Least rise of the mean brightness that is a flash, 8-bit levels")
      ->capture_default_str();
  cmd->add_option("--fps", a->o.fps, "Session frame rate (default: the first video's)");
  cmd->add_option("--plate-from", a->o.plate_from_s, "Clean plate: start of the empty-studio part of the videos, seconds");
  cmd->add_option("--plate-to", a->o.plate_to_s, "Clean plate: its end, seconds (not included)");
  cmd->add_option("--plate-videos", a->o.plate_videos_dir, "Clean plate: a folder of empty-studio videos, one per camera");
  cmd->add_option("--plate-frames", a->o.max_plate_frames, "Most clean-plate frames kept per camera (spread over the range)")
      ->capture_default_str();
  cmd->add_option("--png-compression", a->o.writer.png_compression, "0..9")->capture_default_str();
  cmd->add_flag("--overwrite", a->o.overwrite, "Replace an existing session folder");
  cmd->add_flag("--quiet", a->quiet, "No progress display");
  cmd->callback([a] { Run(*a); });
}

}  // namespace

HULLCAP_COMMAND(import_video, AddImportVideoCommand);

}  // namespace hullcap::app
