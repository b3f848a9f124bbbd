// hullcap export-video <session>: review videos (studio_app/app_video_export.h).
//
//   hullcap export-video take1                          # review/grid.mp4: every camera, silhouettes, skeleton
//   hullcap export-video take1 --camera cam00 --camera cam05  # review/cam00.mp4, review/cam05.mp4
//   hullcap export-video take1 --layout per-camera      # one video of each camera
//   hullcap export-video take1 --turntable --frame 40   # review/turntable.mp4: hull + skeleton, orbiting
#include "studio_app/commands.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "studio_app/app_progress.h"
#include "studio_app/app_video_export.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;

struct ExportVideoArgs {
  std::string session;
  std::string layout;  // "" = grid, or per-camera when --camera is given
  bool no_silhouettes = false, no_skeleton = false, quiet = false;
  ReviewVideoOptions o;
};

void Run(ExportVideoArgs& a) {
  ReviewVideoOptions o = a.o;
  const std::string layout = !a.layout.empty() ? a.layout : o.cameras.empty() ? "grid" : "per-camera";
  if (layout == "grid") {
    o.layout = ReviewLayout::kGrid;
  } else if (layout == "per-camera") {
    o.layout = ReviewLayout::kPerCamera;
  } else {
    throw InputError("export-video: --layout must be grid or per-camera, not '" + a.layout + "'");
  }
  o.silhouettes = !a.no_silhouettes;
  o.skeleton = !a.no_skeleton;
  ProgressBar bar(o.turntable ? "turntable" : "frames", !a.quiet);
  o.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const ReviewVideoResult r = WriteReviewVideos(a.session, o);
  bar.Finish();
  for (const std::string& n : r.notes) std::printf("  note: %s\n", n.c_str());
  if (!r.codec_note.empty()) std::printf("  note: %s\n", r.codec_note.c_str());
  for (const std::string& f : r.files) std::printf("  wrote %s\n", f.c_str());
  std::printf("%s\n", r.Summary().c_str());

  nlohmann::ordered_json used;
  used["command"] = "export-video";
  used["session"] = a.session;
  used["layout"] = o.turntable ? "turntable" : layout;
  used["cameras"] = o.cameras;
  used["first"] = o.first_frame;
  used["count"] = o.frame_count;
  used["tile_width"] = o.tile_width;
  used["silhouettes"] = o.silhouettes;
  used["skeleton"] = o.skeleton;
  used["codec"] = o.codec;
  used["codec_used"] = r.codec;
  used["fps"] = o.fps;
  if (o.turntable) {
    used["turntable_frame"] = o.turntable_frame;
    used["turntable_steps"] = o.turntable_steps;
    used["turntable_deg_per_frame"] = o.turntable_deg_per_frame;
    used["turntable_size"] = o.turntable_size;
  }
  used["files"] = r.files;
  const fs::path dir = r.files.empty() ? fs::path(a.session) : fs::path(r.files[0]).parent_path();
  WriteFileAtomically((dir / "export_video_options.json").string(), used.dump(2) + "\n");
}

void AddExportVideoCommand(CLI::App& app) {
  auto a = std::make_shared<ExportVideoArgs>();
  auto* cmd = app.add_subcommand("export-video", "Review videos: frames with silhouettes and the tracked skeleton; a turntable");
  cmd->add_option("session", a->session, "Session folder")->required();
  cmd->add_option("--out", a->o.out_dir, "Output folder (default <session>/review)");
  cmd->add_option("--layout", a->layout,
                  "grid (one video of all cameras; the default) or per-camera (one video each; the default with --camera)");
  cmd->add_option("--camera", a->o.cameras, "A camera (name; repeat or separate by commas): one video of each")
      ->delimiter(',');
  cmd->add_option("--first", a->o.first_frame, "First frame (-1 = the session's first)")->capture_default_str();
  cmd->add_option("--count", a->o.frame_count, "Number of frames (-1 = to the end)")->capture_default_str();
  cmd->add_option("--tile-width", a->o.tile_width,
                  "Grid: width of each camera's tile; per camera: the video width (0 = automatic), pixels")
      ->capture_default_str();
  cmd->add_flag("--no-silhouettes", a->no_silhouettes, "Do not overlay the silhouettes");
  cmd->add_flag("--no-skeleton", a->no_skeleton, "Do not overlay the tracked skeleton");
  cmd->add_option("--tracking", a->o.tracking_dir, "Tracking folder (default <session>/tracking)");
  cmd->add_option("--template", a->o.template_path, "Template (default: the one tracking.json names)");
  cmd->add_option("--codec", a->o.codec, "auto (H.264 MP4, else MPEG-4 MP4, else MJPEG AVI), h264, mp4v, mjpg, ffv1")
      ->capture_default_str();
  cmd->add_option("--fps", a->o.fps, "Frame rate of the videos (default: the session's)");
  cmd->add_flag("--turntable", a->o.turntable, "Write review/turntable.mp4: the hull and skeleton from an orbiting camera");
  cmd->add_option("--frame", a->o.turntable_frame, "Turntable of this one frame (default: every frame, the camera moving on)");
  cmd->add_option("--steps", a->o.turntable_steps, "Turntable of one frame: video frames of the full orbit")
      ->capture_default_str();
  cmd->add_option("--degrees-per-frame", a->o.turntable_deg_per_frame, "Turntable of every frame: orbit per frame")
      ->capture_default_str();
  cmd->add_option("--size", a->o.turntable_size, "Turntable picture size, pixels (square)")->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "No progress display");
  cmd->callback([a] { Run(*a); });
}

}  // namespace

HULLCAP_COMMAND(export_video, AddExportVideoCommand);

}  // namespace hullcap::app
