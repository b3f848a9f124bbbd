// hullcap rig ring|check|presets|project: make a ring rig, validate a rig file and show what each
// camera sees, list the preset rigs, or project a world point through every camera of a rig.
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "common/input_error.h"
#include "rigs/ring_rig.h"
#include "rigs/rig_io.h"

#include <nlohmann/json.hpp>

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
  check->add_option("rig", *file, "Rig file or preset name")->required();
  check->callback([file] {
    std::vector<std::string> notes;
    const Rig r = LoadRig(ResolveRigFile(*file, "rig"), &notes);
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

  auto* presets = rig->add_subcommand("presets", "List the preset rigs (usable by name as --rig) and their data folder");
  presets->callback([] {
    const DataDir& d = FindDataDir();
    if (d.path.empty()) {
      std::string tried;
      for (const std::string& t : d.tried) tried += "\n  " + t;
      throw InputError("rig presets: no data folder with preset rigs was found; looked in:" + tried +
                       "\nset HULLCAP_DATA_DIR to the folder holding rigs/");
    }
    std::cout << "data folder: " << d.path << " (" << d.found_by << ")\n";
    for (const std::string& name : PresetRigNames()) {
      const std::string path = ResolveRigFile(name, "preset");
      const Rig r = LoadRig(path);
      std::printf("  %-20s %d cameras %dx%d  %s\n", name.c_str(), r.CameraCount(), r.cameras[0].width,
                  r.cameras[0].height, path.c_str());
    }
  });

  // The reference a reader in another language checks its projection against (docs/python.md).
  auto* project = rig->add_subcommand("project", "Project a world point (metres) through every camera of a rig");
  auto project_rig = std::make_shared<std::string>();
  auto point = std::make_shared<std::vector<double>>();
  auto as_json = std::make_shared<bool>(false);
  project->add_option("rig", *project_rig, "Rig file or preset name")->required();
  project->add_option("point", *point, "World point x y z, metres")->expected(3)->required();
  project->add_flag("--json", *as_json, "Print JSON (every number to full precision)");
  project->callback([project_rig, point, as_json] {
    const Rig r = LoadRig(ResolveRigFile(*project_rig, "rig"));
    const Eigen::Vector3d X((*point)[0], (*point)[1], (*point)[2]);
    nlohmann::json out;
    out["rig"] = r.name;
    out["point"] = {X.x(), X.y(), X.z()};
    out["cameras"] = nlohmann::json::array();
    for (const Camera& c : r.cameras) {
      Eigen::Vector2d uv;
      const bool in_front = c.Project(X, &uv);
      nlohmann::json cam = {{"camera", c.name}, {"in_front", in_front}};
      if (in_front) {
        cam["u"] = uv.x();
        cam["v"] = uv.y();
        cam["in_image"] = c.InImage(uv);
      }
      out["cameras"].push_back(cam);
      if (!*as_json) {
        if (in_front)
          std::printf("  %-8s u=%.4f v=%.4f px%s\n", c.name.c_str(), uv.x(), uv.y(), c.InImage(uv) ? "" : "  (outside the image)");
        else
          std::printf("  %-8s behind the camera\n", c.name.c_str());
      }
    }
    if (*as_json) std::cout << out.dump(1) << "\n";
  });
}

}  // namespace

HULLCAP_COMMAND(rig, AddRigCommand);

}  // namespace hullcap::app
