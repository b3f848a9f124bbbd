// hullcap rig-import / rig-export: converts calibrations of other tools (EasyMocap OpenCV YAML, CMU
// Panoptic JSON, Pose2Sim/Anipose TOML) to and from hullcap rig files (docs/formats.md).
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "rigs/calibration/rig_interchange.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"

#include <cstdio>
#include <filesystem>
#include <memory>

namespace hullcap::app {

namespace {
namespace fs = std::filesystem;

struct ImportArgs {
  std::string format;
  std::vector<std::string> inputs;
  std::string out;
  std::string size;
  std::vector<double> volume;
  RigImportOptions opts;
};

void AddRigImportCommand(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand("rig-import", "Convert another tool's calibration into a hullcap rig file");
  cmd->add_option("--format", a->format, "easymocap (intri.yml + extri.yml), panoptic (JSON) or toml")->required();
  cmd->add_option("inputs", a->inputs,
                  "Input file(s): easymocap: a folder with intri.yml and extri.yml, or the two files; "
                  "panoptic/toml: the file")
      ->required();
  cmd->add_option("--out", a->out, "Rig file to write")->required();
  cmd->add_option("--name", a->opts.name, "Rig name")->capture_default_str();
  cmd->add_option("--units", a->opts.units, "Unit of the file's translations: m, cm, mm (default: the format's)");
  cmd->add_option("--up", a->opts.up_axis, "The file's world axis that points up (+x, -x, +y, -y, +z, -z)")
      ->capture_default_str();
  cmd->add_option("--size", a->size, "Image size WxH when the file has none (EasyMocap without H_/W_)");
  cmd->add_option("--volume", a->volume, "Capture volume minx miny minz maxx maxy maxz (metres, after --up)")
      ->expected(6);
  cmd->add_option("--camera-type", a->opts.panoptic_type, "Panoptic: only cameras of this type (hd, vga, ...)");
  cmd->callback([a] {
    RigImportOptions o = a->opts;
    if (!a->size.empty() && std::sscanf(a->size.c_str(), "%dx%d", &o.width, &o.height) != 2)
      throw InputError("rig-import: --size must look like 1920x1080");
    if (a->volume.size() == 6) {
      CaptureVolume v;
      v.min = Eigen::Vector3d(a->volume[0], a->volume[1], a->volume[2]);
      v.max = Eigen::Vector3d(a->volume[3], a->volume[4], a->volume[5]);
      o.capture_volume = v;
    }
    const RigFormat format = ParseRigFormat(a->format, "rig-import --format");
    RigImport imported;
    if (format == RigFormat::kEasyMocap) {
      std::string intri, extri;
      if (a->inputs.size() == 1 && fs::is_directory(a->inputs[0])) {
        intri = (fs::path(a->inputs[0]) / "intri.yml").string();
        extri = (fs::path(a->inputs[0]) / "extri.yml").string();
      } else if (a->inputs.size() == 2) {
        intri = a->inputs[0], extri = a->inputs[1];
      } else {
        throw InputError("rig-import: easymocap needs a folder with intri.yml and extri.yml, or the two files");
      }
      imported = ImportEasyMocap(intri, extri, o);
    } else if (a->inputs.size() != 1) {
      throw InputError(std::string("rig-import: ") + ToString(format) + " takes one input file");
    } else if (format == RigFormat::kPanoptic) {
      imported = ImportPanoptic(a->inputs[0], o);
    } else {
      imported = ImportCalibrationToml(a->inputs[0], o);
    }
    for (const std::string& w : imported.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    SaveRig(imported.rig, a->out);
    std::printf("wrote %s: %d cameras from %s (%s)\n", a->out.c_str(), imported.rig.CameraCount(),
                a->inputs[0].c_str(), ToString(format));
  });
}

void AddRigExportCommand(CLI::App& app) {
  auto rig_file = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("easymocap");
  auto out = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("rig-export", "Write a hullcap rig in another tool's calibration format");
  cmd->add_option("rig", *rig_file, "Rig file or preset name")->required();
  cmd->add_option("--format", *format, "easymocap (a folder with intri.yml, extri.yml), panoptic or toml")
      ->capture_default_str();
  cmd->add_option("--out", *out, "Output folder (easymocap) or file")->required();
  cmd->callback([rig_file, format, out] {
    const Rig rig = LoadRig(ResolveRigFile(*rig_file, "rig"));
    switch (ParseRigFormat(*format, "rig-export --format")) {
      case RigFormat::kEasyMocap: ExportEasyMocap(rig, *out); break;
      case RigFormat::kPanoptic: ExportPanoptic(rig, *out); break;
      case RigFormat::kToml: ExportCalibrationToml(rig, *out); break;
    }
    std::printf("wrote %s: %d cameras (%s)\n", out->c_str(), rig.CameraCount(), format->c_str());
  });
}
}  // namespace

HULLCAP_COMMAND(rig_import, AddRigImportCommand);
HULLCAP_COMMAND(rig_export, AddRigExportCommand);

}  // namespace hullcap::app
