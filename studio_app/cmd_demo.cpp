// hullcap demo: the simulated 16-camera studio end to end (studio_app/app_demo.h).
#include "studio_app/app_demo.h"
#include "studio_app/commands.h"

#include <cstdlib>

namespace hullcap::app {
namespace {

void AddDemoCommand(CLI::App& app) {
  auto* demo = app.add_subcommand(
      "demo", "Run the simulated 16-camera studio end to end: record through Aravis fake cameras, key, carve, "
              "build the template, track, export BVH/CSV/JSON and the report, with accuracy against ground truth");
  auto o = std::make_shared<DemoOptions>();
  demo->add_option("--out", o->out_dir, "Output folder (recreated)")->capture_default_str();
  demo->add_option("--frames", o->performance_frames, "Frames of the performance")->capture_default_str();
  demo->add_option("--motion", o->motion, "Performance motion (walk_in_place, walk_path, gestures, squat_lift, turn, arm_against_torso)")
      ->capture_default_str();
  demo->add_option("--height", o->height, "Performer height, metres (1.50-2.00)")->capture_default_str();
  demo->add_option("--build", o->build, "Performer build, 0 slim .. 1 heavy")->capture_default_str();
  demo->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  demo->add_flag("!--no-aravis", o->aravis, "Use the renders directly instead of recording through Aravis fake cameras");
  demo->add_flag("!--no-report", o->report, "Skip the rendered report");
  demo->add_option("--live-seconds", o->live_seconds,
                   "At the end, play the performance live (key, carve, track in memory) for this long (0 = not)")
      ->capture_default_str();
  demo->callback([o] {
    const int rc = RunDemo(*o);
    if (rc != 0) std::exit(rc);
  });
}

}  // namespace

HULLCAP_COMMAND(demo, AddDemoCommand);

}  // namespace hullcap::app
