// hullcap rig ring|check: make a ring rig, or validate a rig file and show what each camera sees.
#include "studio_app/commands.h"

#include "rigs/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

namespace hullcap::app {

namespace {
void AddRigCommand(CLI::App& app) {
  CLI::App* rig = app.add_subcommand("rig", "Make or check camera rig files");
  rig->require_subcommand(1);

  auto* ring = rig->add_subcommand("ring", "Write a rig of cameras on rings around the capture volume");
  auto opts = std::make_shared<RingRigOptions>();
  auto out = std::make_shared<std::string>();
  ring->add_option("--out", *out, "Rig file to write")->required();
  ring->add_option("--name", opts->name, "Rig name")->capture_default_str();
  ring->add_option("--width", opts->width, "Image width in pixels")->capture_default_str();
  ring->add_option("--height", opts->height, "Image height in pixels")->capture_default_str();
  ring->add_option("--radius", opts->radius, "Ring radius in metres")->capture_default_str();
  ring->add_option("--per-ring", opts->cameras_per_ring, "Cameras per ring")->capture_default_str();
  ring->add_option("--heights", opts->ring_heights, "Ring heights in metres")->capture_default_str();
  auto volume = std::make_shared<std::vector<double>>();
  ring->add_option("--volume", *volume,
                   "Capture volume: half width (x and y) and height in metres (default 1.0 2.2: 2 x 2 x 2.2 m)")
      ->expected(2);
  ring->add_option("--look-at", opts->look_at_height, "Height every camera aims at, metres")->capture_default_str();
  ring->callback([opts, out, volume] {
    if (volume->size() == 2) {
      opts->capture_volume.min = Eigen::Vector3d(-(*volume)[0], -(*volume)[0], 0.0);
      opts->capture_volume.max = Eigen::Vector3d((*volume)[0], (*volume)[0], (*volume)[1]);
    }
    if (const std::string e = opts->Check(); !e.empty()) throw InputError("rig ring: " + e);
    const Rig r = MakeRingRig(*opts);
    SaveRig(r, *out);
    std::cout << "wrote " << *out << ": " << r.CameraCount() << " cameras, " << r.cameras[0].width << "x"
              << r.cameras[0].height << "\n";
  });

  auto* check = rig->add_subcommand("check", "Validate a rig file and report what each camera sees");
  auto file = std::make_shared<std::string>();
  check->add_option("rig", *file, "Rig file")->required();
  check->callback([file] {
    std::vector<std::string> notes;
    const Rig r = LoadRig(*file, &notes);
    std::cout << "rig '" << r.name << "': " << r.CameraCount() << " cameras, valid\n";
    for (const std::string& n : notes) std::cout << "  note: " << n << "\n";
    int partial = 0;
    for (const Camera& c : r.cameras) {
      const double f = VisibleVolumeFraction(c, r.capture_volume, 11);
      const Eigen::Vector3d C = c.Centre();
      std::printf("  %-8s %-12s %dx%d  f=%.1f px  centre=(%.2f, %.2f, %.2f) m  sees %.1f%% of the volume\n",
                  c.name.c_str(), c.serial.c_str(), c.width, c.height, c.fx(), C.x(), C.y(), C.z(), 100.0 * f);
      if (f < 1.0) ++partial;
    }
    if (partial) std::cout << partial << " camera(s) do not see the whole capture volume\n";
  });
}

}  // namespace

HULLCAP_COMMAND(rig, AddRigCommand);

}  // namespace hullcap::app
