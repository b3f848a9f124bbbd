// hullcap demo: the simulated studio end to end (grows with the pipeline).
#include "studio_app/commands.h"

#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"

#include <filesystem>
#include <iostream>

namespace hullcap::app {

namespace {
void AddDemoCommand(CLI::App& app) {
  auto* demo = app.add_subcommand("demo", "Run the simulated 16-camera studio end to end");
  auto out = std::make_shared<std::string>("hullcap_demo");
  demo->add_option("--out", *out, "Output folder")->capture_default_str();
  demo->callback([out] {
    std::filesystem::create_directories(*out);
    RingRigOptions o;
    o.width = 640;
    o.height = 480;
    const Rig rig = MakeRingRig(o);
    const std::string path = *out + "/rig.json";
    SaveRig(rig, path);
    const Rig back = LoadRig(path);
    int full = 0;
    for (const Camera& c : back.cameras) full += VisibleVolumeFraction(c, back.capture_volume, 11) == 1.0;
    std::cout << "demo: rig " << path << ": " << back.CameraCount() << " cameras, " << full
              << " see the whole capture volume\n";
  });
}

}  // namespace

HULLCAP_COMMAND(demo, AddDemoCommand);

}  // namespace hullcap::app
