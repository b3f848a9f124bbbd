// hullcap simulate: film the simulated performer in the simulated blue-screen studio and write a
// session with ground truth (docs/simulator.md).
#include "studio_app/commands.h"

#include "studio_app/app_progress.h"

#include "rigs/atomic_file.h"
#include "rigs/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"
#include "sim/simulate.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace hullcap::app {

namespace {

struct SimulateCommand {
  std::string out;
  std::string rig_file;  // empty: the 16-camera 640x480 ring
  std::string motion = "gestures";
  int frames = -1;
  int first_frame = 0;
  double fps = 30.0;
  double height = 1.75;
  double build = 0.4;
  std::string clothing = "default";
  std::uint32_t body_seed = 1;
  std::uint64_t seed = 1;
  double noise = 2.0;
  bool no_shadow = false, no_spill = false, flat_lighting = false, no_truth_silhouettes = false, overwrite = false;
  int motion_blur = 0;
  int clean_plate = 20;
  double truth_voxel = 0.01;
  double mesh_cell = 0.0;
};

// A session folder is written fresh: stale frames of an earlier, longer run would survive otherwise.
void PrepareFolder(const SimulateCommand& c) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(c.out, ec) || fs::is_empty(c.out, ec)) return;
  if (!c.overwrite)
    throw InputError("simulate: the folder '" + c.out + "' is not empty; choose another --out or pass --overwrite");
  if (!fs::exists(fs::path(c.out) / "session.json"))
    throw InputError("simulate: '" + c.out + "' is not empty and holds no session.json; refusing to delete it");
  fs::remove_all(c.out, ec);
  if (ec) throw InputError("simulate: cannot clear '" + c.out + "': " + ec.message());
}

void Run(const SimulateCommand& c) {
  sim::SimulateOptions o;
  o.out_dir = c.out;
  if (c.rig_file.empty()) {
    RingRigOptions ro;
    ro.name = "studio16_640x480";
    ro.width = 640;
    ro.height = 480;
    o.rig = MakeRingRig(ro);
  } else {
    o.rig = LoadRig(c.rig_file);
  }
  o.motion = sim::ParseMotion(c.motion);
  o.frame_count = c.frames;
  o.first_frame = c.first_frame;
  o.fps = c.fps;
  o.performer.height = c.height;
  o.performer.build = c.build;
  o.performer.seed = c.body_seed;
  o.performer.clothing = sim::ParseClothing(c.clothing);
  o.performer.mesh_cell = c.mesh_cell;
  o.seed = c.seed;
  o.studio.noise_sigma = c.noise;
  o.studio.contact_shadow = !c.no_shadow;
  o.studio.blue_spill = !c.no_spill;
  o.studio.uneven_lighting = !c.flat_lighting;
  o.studio.motion_blur_samples = c.motion_blur;
  o.clean_plate_frames = c.clean_plate;
  o.truth_voxel_size = c.truth_voxel;
  o.write_true_silhouettes = !c.no_truth_silhouettes;
  if (const std::string err = o.Check(); !err.empty()) throw InputError("simulate: " + err);

  PrepareFolder(c);
  const int frames = o.frame_count < 0 ? sim::DefaultFrameCount(o.motion) : o.frame_count;
  std::cout << "simulating '" << c.motion << "': " << frames << " frames, " << o.rig.CameraCount() << " cameras "
            << o.rig.cameras[0].width << "x" << o.rig.cameras[0].height << ", performer " << o.performer.height
            << " m, build " << o.performer.build << ", clothing " << sim::ClothingName(o.performer.clothing) << "\n";
  ProgressBar bar("framesets");
  const sim::SimulateResult r = sim::Simulate(o, [&bar](int done, int total) { bar.Update(done, total); });
  bar.Finish();

  nlohmann::json used;
  used["command"] = "simulate";
  used["out"] = c.out;
  used["rig"] = c.rig_file.empty() ? nlohmann::json("ring 16 x 640x480 (generated)") : nlohmann::json(c.rig_file);
  used["motion"] = c.motion;
  used["frames"] = frames;
  used["first_frame"] = c.first_frame;
  used["fps"] = c.fps;
  used["height"] = c.height;
  used["build"] = c.build;
  used["clothing"] = sim::ClothingName(o.performer.clothing);
  used["body_seed"] = c.body_seed;
  used["seed"] = c.seed;
  used["noise"] = c.noise;
  used["shadow"] = !c.no_shadow;
  used["spill"] = !c.no_spill;
  used["uneven_lighting"] = !c.flat_lighting;
  used["motion_blur"] = c.motion_blur;
  used["clean_plate"] = c.clean_plate;
  used["truth_voxel"] = c.truth_voxel;
  used["truth_silhouettes"] = !c.no_truth_silhouettes;
  used["mesh_cell"] = c.mesh_cell;
  WriteFileAtomically((std::filesystem::path(c.out) / "simulate_options.json").string(), used.dump(2) + "\n");

  std::printf("wrote %s: %d frames x %d cameras, %d clean-plate frames, ground truth in %s/ground_truth (%.1f s, %.2f s per frameset)\n",
              r.session_dir.c_str(), r.frames_written, o.rig.CameraCount(), r.clean_plate_frames, r.session_dir.c_str(),
              r.seconds, r.seconds / std::max(1, r.frames_written + r.clean_plate_frames));
}

void AddSimulateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Film the simulated performer in the simulated studio, with ground truth");
  auto c = std::make_shared<SimulateCommand>();
  cmd->add_option("--out", c->out, "Session folder to write")->required();
  cmd->add_option("--rig", c->rig_file, "Rig file (default: a generated 16-camera 640x480 ring)");
  cmd->add_option("--motion", c->motion,
                  "scan, walk_in_place, walk_path, gestures, squat_lift, turn or arm_against_torso")
      ->capture_default_str();
  cmd->add_option("--frames", c->frames, "Number of frames (-1: the motion's default)")->capture_default_str();
  cmd->add_option("--first-frame", c->first_frame, "Index of the first frame")->capture_default_str();
  cmd->add_option("--fps", c->fps, "Frames per second")->capture_default_str();
  cmd->add_option("--height", c->height, "Performer's standing height, metres (1.50-2.00)")->capture_default_str();
  cmd->add_option("--build", c->build, "Performer's build, 0 = slim .. 1 = heavy")->capture_default_str();
  cmd->add_option("--clothing", c->clothing, "default or navy_trousers")->capture_default_str();
  cmd->add_option("--body-seed", c->body_seed, "Seed of the performer's proportions")->capture_default_str();
  cmd->add_option("--seed", c->seed, "Seed of the sensor noise")->capture_default_str();
  cmd->add_option("--noise", c->noise, "Sensor noise sigma, 8-bit levels (0 = none)")->capture_default_str();
  cmd->add_flag("--no-shadow", c->no_shadow, "No contact shadow under the feet");
  cmd->add_flag("--no-spill", c->no_spill, "No blue spill on the performer's outline");
  cmd->add_flag("--flat-lighting", c->flat_lighting, "Evenly lit screen, no vignetting");
  cmd->add_option("--motion-blur", c->motion_blur, "Sub-frame poses averaged per frame (0 = off)")->capture_default_str();
  cmd->add_option("--clean-plate", c->clean_plate, "Frames of the empty studio to record")->capture_default_str();
  cmd->add_option("--truth-voxel", c->truth_voxel, "Voxel size of the true occupancy, metres (0 = none)")
      ->capture_default_str();
  cmd->add_flag("--no-truth-silhouettes", c->no_truth_silhouettes, "Do not write the true silhouettes");
  cmd->add_flag("--overwrite", c->overwrite, "Replace an existing session in --out");
  cmd->add_option("--mesh-cell", c->mesh_cell, "Skin polygonisation cell, metres (0 = automatic)")->capture_default_str();
  cmd->callback([c] { Run(*c); });
}

}  // namespace

HULLCAP_COMMAND(simulate, AddSimulateCommand);

}  // namespace hullcap::app
