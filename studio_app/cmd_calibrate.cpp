// hullcap calibrate <session>: calibrates the rig from a ChArUco calibration session (docs/calibration.md).
// Writes <out>/rig.json, <out>/calibration_report.json and <out>/calibrate_options.json
// (default <out> = <session>/calibration).
#include "studio_app/commands.h"

#include "common/atomic_file.h"
#include "rigs/calibration/rig_calibration.h"
#include "rigs/calibration/rig_comparison.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "session/session.h"
#include "session/session_layout.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;

struct CalibrateArgs {
  std::string session;
  std::string out;
  std::string truth;
  bool no_truth = false;
  RigCalibrationOptions opts;
};

std::string OptionsJson(const RigCalibrationOptions& o, const std::string& session, int floor_frame) {
  nlohmann::ordered_json j;
  j["session"] = session;
  j["floor_frame"] = floor_frame;
  j["detection"] = {{"min_corners", o.detection.min_corners},
                    {"min_marker_perimeter_rate", o.detection.min_marker_perimeter_rate},
                    {"refine_markers", o.detection.refine_markers}};
  j["intrinsics"] = {{"min_views", o.intrinsics.min_views},
                     {"fix_k3", o.intrinsics.fix_k3},
                     {"reject_factor", o.intrinsics.reject_factor},
                     {"reject_floor_px", o.intrinsics.reject_floor_px},
                     {"max_view_angle_deg", o.intrinsics.max_view_angle_deg},
                     {"max_rounds", o.intrinsics.max_rounds}};
  j["bundle"] = {{"huber_px", o.bundle.huber_px},
                 {"outlier_px", o.bundle.outlier_px},
                 {"max_iterations", o.bundle.max_iterations},
                 {"fix_k3", o.bundle.fix_k3},
                 {"fix_intrinsics", o.bundle.fix_intrinsics}};
  j["max_view_angle_deg"] = o.max_view_angle_deg;
  j["max_view_pnp_rms_px"] = o.max_view_pnp_rms_px;
  j["coverage_grid"] = o.coverage_grid;
  return j.dump(1) + "\n";
}

void AddCalibrateCommand(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand("calibrate", "Calibrate the rig from a ChArUco calibration session");
  cmd->add_option("session", a->session, "Calibration session folder")->required();
  cmd->add_option("--out", a->out, "Output folder (default: <session>/calibration)");
  cmd->add_option("--floor-frame", a->opts.floor_frame,
                  "Frame with the board lying on the floor (default: session.json \"floor_frame\")");
  cmd->add_flag("--fix-k3", a->opts.intrinsics.fix_k3, "Keep the k3 distortion coefficient at zero");
  cmd->add_option("--min-corners", a->opts.detection.min_corners, "Corners a view needs to be used")
      ->capture_default_str();
  cmd->add_option("--huber", a->opts.bundle.huber_px, "Robust loss scale in pixels")->capture_default_str();
  cmd->add_option("--outlier", a->opts.bundle.outlier_px, "Corner error (pixels) above which a corner is dropped")
      ->capture_default_str();
  cmd->add_option("--max-view-angle", a->opts.max_view_angle_deg,
                  "Views seeing the board more obliquely than this (degrees) are not used")
      ->capture_default_str();
  cmd->add_option("--truth", a->truth,
                  "Rig to compare with (default: <session>/ground_truth/rig.json when it exists)");
  cmd->add_flag("--no-truth", a->no_truth, "Do not compare with a ground-truth rig");
  cmd->callback([a] {
    RigCalibrationOptions o = a->opts;
    o.bundle.fix_k3 = o.intrinsics.fix_k3;
    if (const std::string err = o.Check(); !err.empty()) throw InputError("calibrate: " + err);
    const Session session = Session::Open(a->session);
    const std::string out = a->out.empty() ? (fs::path(a->session) / "calibration").string() : a->out;
    const int floor_frame = o.floor_frame >= 0 ? o.floor_frame : SessionFloorFrame(session);
    std::printf("calibrate: %s, %d cameras, %d frames, floor board in frame %d\n", a->session.c_str(),
                session.rig().CameraCount(), session.info().frame_count, floor_frame);
    std::fflush(stdout);
    const RigCalibrationResult r = CalibrateSession(session, o, [](const std::string& s) {
      std::fprintf(stderr, "  %s\n", s.c_str());
    });
    fs::create_directories(out);
    WriteFileAtomically((fs::path(out) / "calibrate_options.json").string(), OptionsJson(o, a->session, floor_frame));
    WriteFileAtomically((fs::path(out) / "calibration_report.json").string(), CalibrationReportToJson(r) + "\n");
    for (const std::string& issue : r.issues) std::fprintf(stderr, "warning: %s\n", issue.c_str());
    if (r.status != RigCalibrationStatus::kOk) {
      std::printf("wrote %s/calibration_report.json\n", out.c_str());
      throw InputError("calibration of " + a->session + " failed: " + r.message);
    }
    std::printf("\n%-8s %6s %6s %8s %9s %9s %9s %9s  %s\n", "camera", "views", "used", "corners", "RMS px", "max px",
                "coverage", "fx px", "floor");
    for (std::size_t c = 0; c < r.cameras.size(); ++c) {
      const CameraCalibrationReport& cr = r.cameras[c];
      std::printf("%-8s %6d %6d %8d %9.3f %9.3f %8.0f%% %9.2f  %s\n", cr.name.c_str(), cr.views_detected,
                  cr.views_used, cr.corners_used, cr.rms_px, cr.max_error_px, 100 * cr.coverage,
                  r.rig.cameras[c].fx(), cr.sees_floor_board ? "yes" : "");
    }
    std::printf("%s\n", r.Summary().c_str());
    const std::string rig_path = (fs::path(out) / "rig.json").string();
    SaveRig(r.rig, rig_path);
    std::printf("wrote %s, %s/calibration_report.json, %s/calibrate_options.json (%.1f s)\n", rig_path.c_str(),
                out.c_str(), out.c_str(), r.seconds);
    std::string truth = a->truth;
    if (truth.empty() && !a->no_truth) {
      const fs::path t = fs::path(SessionLayout(a->session).TruthRig());
      if (fs::exists(t)) truth = t.string();
    }
    if (!truth.empty()) {
      const RigDifference d = CompareRigs(r.rig, LoadRig(truth));
      std::printf("against %s (same world frame, no alignment): %s\n", truth.c_str(), d.Summary().c_str());
    }
  });
}
}  // namespace

HULLCAP_COMMAND(calibrate, AddCalibrateCommand);

}  // namespace hullcap::app
