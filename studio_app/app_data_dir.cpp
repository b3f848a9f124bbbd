#include "studio_app/app_data_dir.h"

#include "common/input_error.h"
#include "common/path_within.h"
#include "rigs/rig_io.h"
#include "rigs/ring_rig.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

// Set for this file by studio_app/CMakeLists.txt.
#ifndef HULLCAP_DATA_FROM_BINDIR
#define HULLCAP_DATA_FROM_BINDIR "../share/hullcap"
#endif
#ifndef HULLCAP_BUILD_TREE
#define HULLCAP_BUILD_TREE ""
#endif
#ifndef HULLCAP_SOURCE_TREE
#define HULLCAP_SOURCE_TREE ""
#endif

namespace hullcap::app {

namespace fs = std::filesystem;

namespace {

bool HasRigs(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "rigs", ec);
}

DataDir Lookup() {
  DataDir d;
  if (const char* env = std::getenv("HULLCAP_DATA_DIR"); env && *env) {
    d.tried.push_back(env);
    if (!HasRigs(env))
      throw InputError(std::string("HULLCAP_DATA_DIR is set to '") + env +
                       "', which holds no rigs/ folder; point it at the folder holding rigs/ (e.g. /usr/share/hullcap) "
                       "or unset it");
    d.path = env;
    d.found_by = "HULLCAP_DATA_DIR";
    return d;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = (exe.parent_path() / HULLCAP_DATA_FROM_BINDIR).lexically_normal();
    d.tried.push_back(installed.string());
    if (HasRigs(installed)) {
      d.path = installed.string();
      d.found_by = "installed";
      return d;
    }
    // The source tree only for the executable in its own build tree: an installed or copied hullcap
    // must never depend on a source checkout that happens to be on the machine.
    const fs::path source = HULLCAP_SOURCE_TREE;
    if (!source.empty() && PathWithin(exe, HULLCAP_BUILD_TREE)) {
      d.tried.push_back(source.string());
      if (HasRigs(source)) {
        d.path = source.string();
        d.found_by = "source tree";
      }
    }
  }
  return d;
}

std::string Joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

}  // namespace

const DataDir& FindDataDir() {
  static const DataDir dir = Lookup();
  return dir;
}

std::vector<std::string> PresetRigNames() {
  std::vector<std::string> names;
  const DataDir& d = FindDataDir();
  if (d.path.empty()) return names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(d.path) / "rigs", ec))
    if (e.path().extension() == ".json" && e.is_regular_file(ec)) names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string ResolveRigFile(const std::string& arg, const std::string& option) {
  std::error_code ec;
  if (arg.empty() || fs::is_regular_file(arg, ec) || arg.find('/') != std::string::npos) return arg;
  std::string name = arg;
  if (fs::path(name).extension() == ".json") name = fs::path(name).stem().string();
  const DataDir& d = FindDataDir();
  if (d.path.empty())
    throw InputError(option + " '" + arg + "' is not a rig file, and no data folder with preset rigs was found (looked in: " +
                     Joined(d.tried) + "); give a rig file, or set HULLCAP_DATA_DIR to the folder holding rigs/");
  const fs::path preset = fs::path(d.path) / "rigs" / (name + ".json");
  if (fs::is_regular_file(preset, ec)) return preset.string();
  throw InputError(option + " '" + arg + "' is neither a rig file nor a preset rig; the presets in " +
                   (fs::path(d.path) / "rigs").string() + " are: " + Joined(PresetRigNames()));
}

Rig SimulationRig(const std::string& arg, const std::string& option) {
  if (!arg.empty()) return LoadRig(ResolveRigFile(arg, option));
  RingRigOptions ro;
  ro.name = "studio16_640x480";
  ro.width = 640;
  ro.height = 480;
  return MakeRingRig(ro);
}

}  // namespace hullcap::app
