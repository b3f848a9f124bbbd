// Where the hullcap executable finds the data it ships with (the rig presets, rigs/*.json), with
// or without the source tree (README.md, "Install"). Looked up in this order:
//   1. $HULLCAP_DATA_DIR, when set: a folder holding rigs/ (an error when it holds none);
//   2. next to the executable: <bin>/../share/hullcap (an installed hullcap, or an unpacked package);
//   3. the source tree the executable was built from, only for the executable in its build tree.
#pragma once

#include <string>
#include <vector>

namespace hullcap {
struct Rig;
}

namespace hullcap::app {

struct DataDir {
  std::string path;                // the folder holding rigs/; empty when none was found
  std::string found_by;            // "HULLCAP_DATA_DIR", "installed" or "source tree"
  std::vector<std::string> tried;  // the folders looked at, in order (for messages)
};

// The data folder of this process (looked up once). Throws InputError when HULLCAP_DATA_DIR names
// a folder without rigs/.
const DataDir& FindDataDir();

// Names of the preset rigs (the data folder's rigs/<name>.json), sorted; empty without a data folder.
std::vector<std::string> PresetRigNames();

// The rig file a command's `option` (e.g. "--rig") names: an existing file as given, else a bare
// name ("studio16", "studio16.json") as the preset of that name. A path with a folder in it is
// returned as given (the rig reader reports it missing). Throws InputError, naming the option, the
// presets and the data folder, for a bare name that is neither a file nor a preset.
std::string ResolveRigFile(const std::string& arg, const std::string& option);

// The rig a simulated take is filmed by: the rig file (or preset) `arg` names, or, when it is empty,
// the studio's 16-camera 640x480 ring. Throws InputError as ResolveRigFile and the rig reader do.
Rig SimulationRig(const std::string& arg, const std::string& option);

}  // namespace hullcap::app
