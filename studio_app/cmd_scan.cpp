// hullcap scan <session>: the performer's personal body template from a scan session's hull,
// optionally refined by a range-of-motion session (functional joint centres).
#include "studio_app/commands.h"

#include "studio_app/app_progress.h"

#include "icp/functional/functional_session.h"
#include "skeleton/scan/scan_session.h"

#include <iostream>
#include <memory>

namespace hullcap::app {

namespace {

void AddScanCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "scan", "Build the performer's body template from a scan session's hull (after 'hullcap key' and 'hullcap carve')");
  auto session = std::make_shared<std::string>();
  auto opt = std::make_shared<ScanSessionOptions>();
  auto no_mesh = std::make_shared<bool>(false);
  auto rom = std::make_shared<std::string>();
  auto rom_opt = std::make_shared<FunctionalSessionOptions>();
  cmd->add_option("session", *session, "Scan session folder (with hulls/ from 'hullcap carve --voxel 0.005')")->required();
  cmd->add_option("--frame", opt->frame, "Scan frame (-1 = the usable hull nearest the session's middle frame)")
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "Template file (default <session>/template/template.json)");
  cmd->add_option("--performer", opt->performer, "Performer's name or note, stored in the template");
  cmd->add_option("--facing-tolerance", opt->builder.body.facing_tolerance_deg,
                  "Degrees the performer may turn away from the scan direction (-Y)")
      ->capture_default_str();
  cmd->add_flag("--no-mesh", *no_mesh, "Do not store the hull's mesh in the template");
  cmd->add_option("--rom", *rom,
                  "A range-of-motion session (keyed and carved, e.g. 'hullcap simulate --motion range_of_motion'): "
                  "joint centres are moved to where the segments rotate about each other");
  cmd->add_option("--rom-step", rom_opt->frame_step, "Use every n-th frame of the range-of-motion session")
      ->capture_default_str();
  cmd->add_option("--rom-frames", rom_opt->frame_count, "Frames of the range-of-motion session to use (-1 = all)")
      ->capture_default_str();
  cmd->callback([session, opt, no_mesh, rom, rom_opt] {
    opt->with_mesh = !*no_mesh;
    std::cout << "scan: " << *session << "\n";
    ScanSessionResult r;
    {
      ProgressBar bar("building template");
      r = BuildSessionTemplate(*session, *opt, [&bar](int done, int total) { bar.Update(done, total); });
      bar.Finish();
    }
    std::cout << r.Summary();
    for (const std::string& f : r.written) std::cout << "wrote " << f << "\n";
    if (!r.ok()) {
      std::cerr << "hullcap scan: no template was written. " << r.build.reason
                << " Look at " << r.out_dir << "/scan.png, correct the pose and record the scan again.\n";
      throw CLI::RuntimeError(3);
    }
    if (!rom->empty()) {
      std::cout << "refining the joint centres with the range-of-motion session " << *rom << "\n";
      FunctionalSessionResult f;
      {
        ProgressBar bar("fitting the trial");
        f = RefineTemplateFromTrial(r.template_path, *rom, *rom_opt, [&bar](int done, int total) { bar.Update(done, total); });
        bar.Finish();
      }
      std::cout << f.refinement.Summary();
      for (const std::string& why : f.skipped) std::cout << "  skipped: " << why << "\n";
      std::cout << "wrote " << f.template_path << " (refined), " << f.seed_path << " (from the scan alone), "
                << f.report_path << "\n";
    }
  });
}

}  // namespace

HULLCAP_COMMAND(scan, AddScanCommand);

}  // namespace hullcap::app
