// The demo: the simulated sixteen-camera studio end to end. The simulator renders a performer (with
// ground truth); sixteen in-process Aravis fake cameras show its frames and the real acquisition code
// records a clean plate, a scan and a gesture performance; then keying, carving, the template from the
// scan, tracking, export (BVH, C3D, TRC/MOT, CSV, JSON; raw and filtered) and the report run as a
// studio would run them, and the accuracy against the simulator's ground truth is printed.
#pragma once

#include <string>

namespace hullcap::app {

struct DemoOptions {
  std::string out_dir = "hullcap_demo";  // everything goes below this folder (recreated)
  int performance_frames = 100;          // frames of the gesture performance (>= 10)
  int scan_frames = 3;                   // frames of the scan (the middle one is used)
  int clean_plate_frames = 20;           // >= 20 for the statistical clean-plate model
  double height = 1.75;                  // performer height, metres
  double build = 0.4;                    // 0 slim .. 1 heavy
  std::string motion = "gestures";       // performance motion (sim motion name)
  unsigned seed = 1;
  bool aravis = true;                    // record through Aravis fake cameras (false: use the renders directly)
  bool report = true;                    // render the report (needs Xvfb when no display is set)
  double live_seconds = 5;               // >= 0: the performance played live for this long at the end (0 = not)
  std::string Check() const;
};

// Runs the demo, printing stages, figures and where everything is. Returns the process exit code.
int RunDemo(const DemoOptions& options);

}  // namespace hullcap::app
