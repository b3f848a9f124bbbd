// hullcap simulate: film the simulated performer in the simulated blue-screen studio and write a
// session with ground truth (docs/simulator.md).
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "studio_app/app_progress.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"
#include "sim/performer_corpus.h"
#include "sim/mocap_retarget.h"
#include "sim/simulate.h"

#include <nlohmann/json.hpp>

#include <cmath>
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
  std::string shadows = "soft";  // soft, hard or hard_uneven (hard shadows, light gradients doubled)
  bool no_shadow = false, no_spill = false, flat_lighting = false, no_truth_silhouettes = false, overwrite = false;
  int motion_blur = 0;
  int clean_plate = 20;
  double truth_voxel = 0.01;
  double mesh_cell = 0.0;
  std::string bvh, bvh_map = "auto", bvh_floor = "contact";  // motion capture instead of --motion
  double bvh_start = 0, bvh_duration = -1;
  std::string corpus_performer;  // a validation-corpus performer: body and scan pose
  // Scan-pose overrides (NaN = not given).
  double scan_arms = NAN, scan_arm_flexion = NAN, scan_arm_rotation = NAN, scan_elbows = NAN, scan_legs = NAN,
         scan_knees = NAN, scan_lean = NAN, scan_turn = NAN;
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
  o.rig = SimulationRig(c.rig_file, "--rig");
  o.motion = sim::ParseMotion(c.motion);
  if (!c.bvh.empty()) {
    sim::RetargetOptions ro;
    ro.start_seconds = c.bvh_start;
    // Without --bvh-duration the clip lasts as long as the frames asked for: the path centred is the one used.
    ro.duration_seconds = c.bvh_duration >= 0 ? c.bvh_duration
                          : c.frames > 0      ? (c.first_frame + c.frames - 1) / c.fps
                                              : -1;
    ro.floor = sim::ParseMocapFloor(c.bvh_floor);
    o.mocap = sim::LoadMocapClip(c.bvh, c.bvh_map, ro);
  }
  o.frame_count = c.frames;
  if (o.mocap && c.frames < 0) o.frame_count = std::max(1, o.mocap->FrameCount(c.fps) - c.first_frame);  // the rest of the clip
  o.first_frame = c.first_frame;
  o.fps = c.fps;
  o.performer.height = c.height;
  o.performer.build = c.build;
  o.performer.seed = c.body_seed;
  o.performer.clothing = sim::ParseClothing(c.clothing);
  o.performer.mesh_cell = c.mesh_cell;
  if (!c.corpus_performer.empty()) {
    const sim::CorpusPerformer cp = sim::FindCorpusPerformer(c.corpus_performer);
    o.performer = cp.performer;
    o.performer.mesh_cell = c.mesh_cell;
    o.scan_pose = cp.scan_pose;
    std::cout << "corpus performer " << cp.Describe() << "\n";
  }
  auto set = [](double v, double& field) {
    if (!std::isnan(v)) field = v;
  };
  set(c.scan_arms, o.scan_pose.arm_abduction_deg);
  set(c.scan_arm_flexion, o.scan_pose.arm_flexion_deg);
  set(c.scan_arm_rotation, o.scan_pose.arm_rotation_deg);
  set(c.scan_elbows, o.scan_pose.elbow_flexion_deg);
  set(c.scan_legs, o.scan_pose.hip_abduction_deg);
  set(c.scan_knees, o.scan_pose.knee_flexion_deg);
  set(c.scan_lean, o.scan_pose.lean_deg);
  set(c.scan_turn, o.scan_pose.turn_deg);
  o.seed = c.seed;
  o.studio.noise_sigma = c.noise;
  o.studio.contact_shadow = !c.no_shadow;
  if (c.shadows != "soft" && c.shadows != "hard" && c.shadows != "hard_uneven")
    throw InputError("simulate: --shadows must be soft, hard or hard_uneven, not '" + c.shadows + "'");
  o.studio.shadows = c.shadows == "soft" ? sim::ShadowStyle::kSoft : sim::ShadowStyle::kHard;
  if (c.shadows == "hard_uneven") o.studio.light_gradient = 2.0;
  o.studio.blue_spill = !c.no_spill;
  o.studio.uneven_lighting = !c.flat_lighting;
  o.studio.motion_blur_samples = c.motion_blur;
  o.clean_plate_frames = c.clean_plate;
  o.truth_voxel_size = c.truth_voxel;
  o.write_true_silhouettes = !c.no_truth_silhouettes;
  if (const std::string err = o.Check(); !err.empty()) throw InputError("simulate: " + err);

  PrepareFolder(c);
  const int frames = o.frame_count >= 0 ? o.frame_count
                     : o.mocap          ? o.mocap->FrameCount(o.fps)
                                        : sim::DefaultFrameCount(o.motion);
  if (o.mocap) {
    if (o.first_frame + frames > o.mocap->FrameCount(o.fps))
      throw InputError("simulate: --first-frame " + std::to_string(o.first_frame) + " and --frames " +
                       std::to_string(frames) + " go beyond the clip '" + c.bvh + "' (" +
                       std::to_string(o.mocap->FrameCount(o.fps)) + " frames at this fps from --bvh-start)");
    std::printf("motion capture '%s': joint map %s, up %s, %s, from %.2f s for %.2f s\n", c.bvh.c_str(),
                o.mocap->map_name.c_str(), o.mocap->up_axis.c_str(),
                o.mocap->rest_is_zero_pose ? "zero pose as rest" : "rest from the clip's frames",
                o.mocap->options.start_seconds, o.mocap->duration);
  }
  std::cout << "simulating '" << (c.bvh.empty() ? c.motion : c.bvh) << "': " << frames << " frames, " << o.rig.CameraCount() << " cameras "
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
  if (o.mocap) {
    used["motion"] = "bvh";
    used["bvh"] = c.bvh;
    used["bvh_map"] = o.mocap->map_name;
    used["bvh_start"] = c.bvh_start;
    used["bvh_duration"] = o.mocap->duration;
    used["bvh_floor"] = c.bvh_floor;
  }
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
  used["shadows"] = c.shadows;
  used["spill"] = !c.no_spill;
  used["uneven_lighting"] = !c.flat_lighting;
  used["motion_blur"] = c.motion_blur;
  used["clean_plate"] = c.clean_plate;
  used["truth_voxel"] = c.truth_voxel;
  used["truth_silhouettes"] = !c.no_truth_silhouettes;
  used["mesh_cell"] = c.mesh_cell;
  if (!c.corpus_performer.empty()) used["corpus_performer"] = c.corpus_performer;
  if (o.motion == sim::Motion::kScanPose)
    used["scan_pose"] = {{"arm_abduction_deg", o.scan_pose.arm_abduction_deg},
                         {"arm_flexion_deg", o.scan_pose.arm_flexion_deg},
                         {"arm_rotation_deg", o.scan_pose.arm_rotation_deg},
                         {"elbow_flexion_deg", o.scan_pose.elbow_flexion_deg},
                         {"hip_abduction_deg", o.scan_pose.hip_abduction_deg},
                         {"knee_flexion_deg", o.scan_pose.knee_flexion_deg},
                         {"lean_deg", o.scan_pose.lean_deg},
                         {"side_lean_deg", o.scan_pose.side_lean_deg},
                         {"turn_deg", o.scan_pose.turn_deg},
                         {"asymmetry", o.scan_pose.asymmetry}};
  WriteFileAtomically((std::filesystem::path(c.out) / "simulate_options.json").string(), used.dump(2) + "\n");

  std::printf("wrote %s: %d frames x %d cameras, %d clean-plate frames, ground truth in %s/ground_truth (%.1f s, %.2f s per frameset)\n",
              r.session_dir.c_str(), r.frames_written, o.rig.CameraCount(), r.clean_plate_frames, r.session_dir.c_str(),
              r.seconds, r.seconds / std::max(1, r.frames_written + r.clean_plate_frames));
}

void AddSimulateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Film the simulated performer in the simulated studio, with ground truth");
  auto c = std::make_shared<SimulateCommand>();
  cmd->add_option("--out", c->out, "Session folder to write")->required();
  cmd->add_option("--rig", c->rig_file, "Rig file or preset name (hullcap rig presets; default: a generated 16-camera 640x480 ring)");
  cmd->add_option("--motion", c->motion,
                  "scan, walk_in_place, walk_path, gestures, squat_lift, turn, arm_against_torso or range_of_motion")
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
  cmd->add_option("--shadows", c->shadows,
                  "soft (a soft contact shadow), hard (hard, dark contact and cast shadows from two key lights) "
                  "or hard_uneven (hard, and the floor's and wall's light gradients doubled)")
      ->capture_default_str();
  cmd->add_flag("--no-spill", c->no_spill, "No blue spill on the performer's outline");
  cmd->add_flag("--flat-lighting", c->flat_lighting, "Evenly lit screen, no vignetting");
  cmd->add_option("--motion-blur", c->motion_blur, "Sub-frame poses averaged per frame (0 = off)")->capture_default_str();
  cmd->add_option("--clean-plate", c->clean_plate, "Frames of the empty studio to record")->capture_default_str();
  cmd->add_option("--truth-voxel", c->truth_voxel, "Voxel size of the true occupancy, metres (0 = none)")
      ->capture_default_str();
  cmd->add_flag("--no-truth-silhouettes", c->no_truth_silhouettes, "Do not write the true silhouettes");
  cmd->add_flag("--overwrite", c->overwrite, "Replace an existing session in --out");
  cmd->add_option("--mesh-cell", c->mesh_cell, "Skin polygonisation cell, metres (0 = automatic)")->capture_default_str();
  cmd->add_option("--bvh", c->bvh, "Motion-capture clip (BVH) to drive the performer instead of --motion");
  cmd->add_option("--bvh-map", c->bvh_map, "Joint map: auto, cmu, cc, daz or a map file (.json)")->capture_default_str();
  cmd->add_option("--bvh-start", c->bvh_start, "Clip time of the first frame, seconds")->capture_default_str();
  cmd->add_option("--bvh-duration", c->bvh_duration, "Seconds of the clip to use (-1: to its end)")->capture_default_str();
  cmd->add_option("--bvh-floor", c->bvh_floor, "Feet on the floor: contact, clip (lowest frame) or frame (every frame)")
      ->capture_default_str();
  auto* corpus = cmd->add_option("--corpus-performer", c->corpus_performer,
                                 "A validation-corpus performer (tune-01 .., heldout-01 ..): body, clothing and scan pose");
  for (const char* body_option : {"--height", "--build", "--body-seed", "--clothing"})
    corpus->excludes(cmd->get_option(body_option));
  cmd->add_option("--scan-arms", c->scan_arms, "Scan pose: upper arms from the torso, degrees (default 40)");
  cmd->add_option("--scan-arm-flexion", c->scan_arm_flexion, "Scan pose: upper arms forward, degrees (default 0)");
  cmd->add_option("--scan-arm-rotation", c->scan_arm_rotation,
                  "Scan pose: external rotation of the upper arms, degrees; turns the elbows' bend outward (default 0)");
  cmd->add_option("--scan-elbows", c->scan_elbows, "Scan pose: elbow flexion, degrees (default 4)");
  cmd->add_option("--scan-legs", c->scan_legs, "Scan pose: each leg out from the vertical, degrees (default 7)");
  cmd->add_option("--scan-knees", c->scan_knees, "Scan pose: knee flexion, degrees (default 0)");
  cmd->add_option("--scan-lean", c->scan_lean, "Scan pose: forward lean of the whole body, degrees (default 0)");
  cmd->add_option("--scan-turn", c->scan_turn, "Scan pose: turn away from the scan direction, degrees (default 0)");
  cmd->callback([c] { Run(*c); });
}

}  // namespace

HULLCAP_COMMAND(simulate, AddSimulateCommand);

}  // namespace hullcap::app
