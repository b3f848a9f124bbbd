// hullcap simulate-calibration: a simulated ChArUco calibration session through a known rig, with the
// true rig and board poses under ground_truth/ (docs/calibration.md).
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "sim/boards/calibration_session.h"

#include <cstdio>
#include <memory>

namespace hullcap::app {

namespace {
void AddSimulateCalibrationCommand(CLI::App& app) {
  auto o = std::make_shared<sim::CalibrationSessionOptions>();
  auto rig_file = std::make_shared<std::string>("studio16_640x480");
  auto* cmd = app.add_subcommand("simulate-calibration",
                                 "Render a ChArUco calibration session through a rig (truth in ground_truth/)");
  cmd->add_option("--rig", *rig_file, "True rig to film through: a rig file or preset name (hullcap rig presets)")->capture_default_str();
  cmd->add_option("--out", o->out_dir, "Session folder to create")->required();
  cmd->add_option("--boards", o->placements.held_count, "Board placements held in the volume")->capture_default_str();
  cmd->add_option("--floor-boards", o->placements.extra_floor_boards,
                  "Extra placements lying on the floor (besides the one defining the world)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Noise seed")->capture_default_str();
  cmd->add_option("--pose-seed", o->placements.seed, "Board placement seed")->capture_default_str();
  cmd->add_option("--noise", o->render.noise_sigma, "Sensor noise, 8-bit levels")->capture_default_str();
  cmd->add_option("--supersampling", o->render.supersampling, "n x n samples per pixel")->capture_default_str();
  cmd->add_option("--squares-x", o->board.squares_x, "Board squares along x")->capture_default_str();
  cmd->add_option("--squares-y", o->board.squares_y, "Board squares along y")->capture_default_str();
  cmd->add_option("--square", o->board.square_length, "Square side, metres")->capture_default_str();
  cmd->add_option("--marker", o->board.marker_length, "Marker side, metres")->capture_default_str();
  cmd->callback([o, rig_file] {
    sim::CalibrationSessionOptions opts = *o;
    opts.rig = LoadRig(ResolveRigFile(*rig_file, "--rig"));
    if (const std::string err = opts.Check(); !err.empty()) throw InputError("simulate-calibration: " + err);
    int last = -1;
    const sim::CalibrationSessionResult r = sim::SimulateCalibrationSession(opts, [&](int done, int total) {
      const int decile = 10 * done / total;
      if (decile != last) std::fprintf(stderr, "  rendered %d/%d board placements\n", done, total);
      last = decile;
    });
    std::printf("%s\n", r.Summary().c_str());
  });
}
}  // namespace

HULLCAP_COMMAND(simulate_calibration, AddSimulateCalibrationCommand);

}  // namespace hullcap::app
