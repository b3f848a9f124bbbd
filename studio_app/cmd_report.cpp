// hullcap report <session>: renders (offscreen, VTK) the hull with the fitted skeleton for chosen
// frames and the camera rig, plots joint angles and the fit over time, and writes
// <session>/report/index.html with the session's capture, keying, carving and tracking statistics.
#include "studio_app/commands.h"

#include "common/input_error.h"
#include "studio_app/app_session_report.h"

#include <filesystem>
#include <iostream>
#include <memory>

namespace hullcap::app {

namespace {

struct ReportArgs {
  std::string session;
  SessionReportOptions options;
};

void AddReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Render a tracked session's report: views, plots, statistics (<session>/report/)");
  auto a = std::make_shared<ReportArgs>();
  SessionReportOptions& o = a->options;
  cmd->add_option("session", a->session, "Tracked session folder (with tracking/ from 'hullcap track')")->required();
  cmd->add_option("--template", o.template_path, "Body template (default: the one 'hullcap track' used)");
  cmd->add_option("--tracking", o.tracking_dir, "Folder of the pose files (default <session>/tracking)");
  cmd->add_option("--out", o.out_dir, "Output folder (default <session>/report)");
  cmd->add_option("--frames", o.frames, "Frames to render (default: first, middle, last and the worst fit)")
      ->delimiter(',');
  cmd->add_option("--joints", o.plot_joints, "Joints whose angles are plotted")->delimiter(',')->capture_default_str();
  cmd->add_option("--size", o.image_size, "Size of the rendered views, pixels")->capture_default_str();
  cmd->callback([a] {
    if (!std::filesystem::is_directory(a->session))
      throw InputError("report: the session folder " + a->session + " does not exist.");
    std::cout << "report: rendering " << a->session << " ...\n" << std::flush;
    const SessionReportResult r = WriteSessionReport(a->session, a->options);
    for (const std::string& l : r.accuracy_lines) std::cout << "  " << l << "\n";
    std::cout << r.Summary() << "\n";
  });
}

}  // namespace

HULLCAP_COMMAND(report, AddReportCommand);

}  // namespace hullcap::app
