// hullcap export <session>: the tracked motion for animation — BVH (Y up, centimetres), joint centres
// and joint angles as CSV, all of it as JSON — and for biomechanics — C3D, TRC and MOT, optionally
// low-pass filtered too — into <session>/export/ (docs/formats.md, "Motion export"; docs/export.md).
#include "studio_app/commands.h"

#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/app_motion_export.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

namespace hullcap::app {

namespace {

std::string Number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

struct ExportArgs {
  std::string session;
  MotionExportOptions options;
  bool rest_for_flagged = false;
  bool skip_poor = false;
  std::string gaps = "bridge";
};

void AddExportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "Export a tracked session's motion as BVH, C3D, TRC/MOT, CSV and JSON (<session>/export/)");
  auto a = std::make_shared<ExportArgs>();
  MotionExportOptions& o = a->options;
  cmd->add_option("session", a->session, "Tracked session folder (with tracking/ from 'hullcap track')")->required();
  cmd->add_option("--template", o.template_path, "Body template (default: the one 'hullcap track' used)");
  cmd->add_option("--tracking", o.tracking_dir, "Folder of the pose files (default <session>/tracking)");
  cmd->add_option("--out", o.out_dir, "Output folder (default <session>/export)");
  cmd->add_option("--formats", o.formats, "Comma-separated, any of bvh, c3d, trc, mot, csv, json")->delimiter(',')->capture_default_str();
  cmd->add_option("--decimals", o.bvh_decimals, "Decimals of the BVH motion values")->capture_default_str();
  cmd->add_flag("--rest-for-flagged", a->rest_for_flagged,
                "BVH: write the rest pose at failed frames instead of holding the last good pose");
  cmd->add_flag("--skip-poor", a->skip_poor, "Treat poor fits like failed ones (not exported, held in the BVH)");
  cmd->add_flag("--filter", o.filter, "Also write zero-phase low-pass filtered copies (motion_filtered.*)");
  cmd->add_option("--filter-cutoff", o.filter_options.cutoff_hz,
                  "Filter cutoff, Hz (4th-order Butterworth run forwards and backwards; below half the frame rate)")
      ->capture_default_str();
  cmd->add_option("--gaps", a->gaps, "Failed frames when filtering: bridge (interpolate, then filter) or keep")
      ->capture_default_str();
  cmd->add_option("--max-bridge", o.filter_options.max_bridge_seconds,
                  "Longest gap of failed frames bridged, seconds (longer ones stay gaps)")
      ->capture_default_str();
  cmd->add_option("--spike-deg", o.filter_options.spike_deg,
                  "Before filtering, a joint rotation this far (degrees) from its 7-frame neighbourhood is a spike and "
                  "is interpolated (0 = off)")
      ->capture_default_str();
  cmd->add_option("--spike-m", o.filter_options.spike_m,
                  "The same for the root position, metres (0 = off)")
      ->capture_default_str();
  cmd->add_flag("--filter-poor", o.filter_options.filter_poor,
                "Use poor fits as data for the filter (default: they are bridged or kept as gaps like failed frames)");
  cmd->add_option("--rest", o.rest,
                  "Rest pose of the BVH, FBX and glTF rigs: tpose, apose or scan (default: scan for BVH, tpose for FBX/glTF)");
  cmd->add_option("--names", o.names, "Joint names: hullcap, mixamo, humanik or unreal")->capture_default_str();
  cmd->add_option("--avatar-triangles", o.avatar_triangles,
                  "FBX/glTF avatar: decimate the template's surface to this many triangles (0 = keep all)")
      ->capture_default_str();
  cmd->callback([a] {
    if (!std::filesystem::is_directory(a->session))
      throw InputError("export: the session folder " + a->session + " does not exist.");
    MotionExportOptions o = a->options;
    o.hold_flagged_frames = !a->rest_for_flagged;
    o.export_poor = !a->skip_poor;
    // Refuse a bad value naming the option it came from, before anything is read or written.
    const std::vector<std::string>& known = MotionExportFormats();
    for (const std::string& f : o.formats)
      if (std::find(known.begin(), known.end(), f) == known.end()) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        throw InputError("export: --formats: '" + f + "' is not one of " + list + ".");
      }
    if (!exporting::ParseGapPolicy(a->gaps, &o.filter_options.gaps))
      throw InputError("export: --gaps must be bridge or keep, not '" + a->gaps + "'.");
    const double fps = Session::Open(a->session).info().fps;
    if (o.filter && (!(o.filter_options.cutoff_hz > 0) || !(o.filter_options.cutoff_hz < 0.5 * fps)))
      throw InputError("export: --filter-cutoff " + Number(o.filter_options.cutoff_hz) +
                       " Hz must be above 0 and below " + Number(0.5 * fps) + " Hz, half the session's " +
                       Number(fps) + " fps.");
    if (!(o.filter_options.max_bridge_seconds >= 0))
      throw InputError("export: --max-bridge must be zero or more seconds, not " +
                       Number(o.filter_options.max_bridge_seconds) + ".");
    if (!(o.filter_options.spike_deg >= 0 && o.filter_options.spike_deg <= 180))
      throw InputError("export: --spike-deg must be within 0 .. 180 degrees, not " + Number(o.filter_options.spike_deg) + ".");
    if (!(o.filter_options.spike_m >= 0))
      throw InputError("export: --spike-m must be zero or more metres, not " + Number(o.filter_options.spike_m) + ".");
    const MotionExportResult r = ExportMotion(a->session, o);
    std::cout << r.Summary() << "\n";
    if (r.valid == 0) throw InputError("export: no frame of " + a->session + " has a usable pose.");
  });
}

}  // namespace

HULLCAP_COMMAND(export, AddExportCommand);

}  // namespace hullcap::app
