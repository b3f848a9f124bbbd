#include "capture/video_file.h"

#include "common/input_error.h"
#include "common/path_within.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>

// Set for this file by capture/CMakeLists.txt.
#ifndef HULLCAP_VIDEO_MODULE_FROM_BINDIR
#define HULLCAP_VIDEO_MODULE_FROM_BINDIR "../lib/hullcap/hullcap_video_io.so"
#endif
#ifndef HULLCAP_VIDEO_MODULE_BUILD
#define HULLCAP_VIDEO_MODULE_BUILD ""
#endif
#ifndef HULLCAP_BUILD_TREE
#define HULLCAP_BUILD_TREE ""
#endif

namespace hullcap {

namespace fs = std::filesystem;

namespace {

struct Candidate {
  std::string path;
  bool from_environment = false;
};

std::vector<Candidate> Candidates() {
  if (const char* env = std::getenv("HULLCAP_VIDEO_MODULE"); env && *env) return {{env, true}};
  std::vector<Candidate> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return out;
  out.push_back({(exe.parent_path() / HULLCAP_VIDEO_MODULE_FROM_BINDIR).lexically_normal().string()});
  // The build tree's module only for a program of that build tree: an installed or copied hullcap
  // must never depend on a build that happens to be on the machine.
  const std::string build = HULLCAP_VIDEO_MODULE_BUILD;
  if (!build.empty() && PathWithin(exe, HULLCAP_BUILD_TREE)) out.push_back({build});
  return out;
}

// The module's entry, loaded once per path (a module stays loaded: its objects may outlive any
// caller's scope). Throws InputError when no candidate loads.
const VideoModuleEntry& Module() {
  static std::mutex mutex;
  static std::map<std::string, const VideoModuleEntry*> loaded;
  const std::vector<Candidate> candidates = Candidates();
  std::lock_guard<std::mutex> lock(mutex);
  std::string tried;
  bool from_environment = false;
  for (const Candidate& c : candidates) {
    from_environment = c.from_environment;
    if (auto it = loaded.find(c.path); it != loaded.end()) return *it->second;
    std::string why;
    std::error_code ec;
    if (!fs::exists(c.path, ec)) {
      why = "not there";
    } else if (void* handle = ::dlopen(c.path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      auto entry_function = reinterpret_cast<VideoModuleEntryFunction>(::dlsym(handle, kVideoModuleEntrySymbol));
      const VideoModuleEntry* entry = entry_function ? entry_function(kVideoModuleVersion) : nullptr;
      if (entry && entry->version == kVideoModuleVersion && entry->new_reader && entry->new_writer) {
        loaded[c.path] = entry;
        return *entry;
      }
      why = entry_function ? "a module of another hullcap version (interface " + std::to_string(kVideoModuleVersion) +
                                 " wanted)"
                           : std::string("no ") + kVideoModuleEntrySymbol + " in it";
      ::dlclose(handle);
    } else {
      const char* e = ::dlerror();
      why = e ? e : "dlopen failed";
    }
    tried += (tried.empty() ? "" : "; ") + c.path + " (" + why + ")";
  }
  if (candidates.empty()) tried = "no path (the executable's own path is unknown)";
  throw InputError("video files are read and written by hullcap's video module (hullcap_video_io.so, OpenCV's "
                   "FFmpeg backend), which could not be loaded: tried " + tried + "; " +
                   (from_environment ? "point HULLCAP_VIDEO_MODULE at the installed module or unset it"
                                     : "reinstall hullcap, or set HULLCAP_VIDEO_MODULE to the module's path"));
}

}  // namespace

std::unique_ptr<VideoFileReader> NewVideoFileReader() { return std::unique_ptr<VideoFileReader>(Module().new_reader()); }

std::unique_ptr<VideoFileWriter> NewVideoFileWriter() { return std::unique_ptr<VideoFileWriter>(Module().new_writer()); }

}  // namespace hullcap
