// Per-frame stages on the command line. Each stage registers once (HULLCAP_STAGE in its
// stage_<name>.cpp) with the options it offers and how it is built for a session; its own command
// (`hullcap key`, `carve`, `track`) and `hullcap batch` both add those options and build the stage
// from here, so an option is declared once. Adding a stage: its module (the FrameStage,
// session/frame_stage.h) and one stage_<name>.cpp here (docs/architecture.md, "Adding a stage").
#pragma once

#include "session/frame_stage.h"
#include "studio_app/distributed/frame_runner.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace hullcap {
class Session;
}

namespace hullcap::app {

// Adds a stage's options to one command line. On the stage's own command every option has its
// name; in `hullcap batch` each is "--<stage>-<name>" and, when no other stage or batch option has
// the same name, also its own name, and options that name one session's folders are left out.
class StageOptions {
 public:
  StageOptions(CLI::App* cmd, std::string stage, bool batch, std::set<std::string> shared_names = {});
  // name: "--voxel" (one long name). Returns nullptr when the option is left out.
  template <class T>
  CLI::Option* Option(const std::string& name, T& value, const std::string& help, bool show_default = true) {
    CLI::Option* o = cmd_->add_option(Names(name), value, help);
    if (show_default) o->capture_default_str();
    names_.insert(name);
    return o;
  }
  CLI::Option* Flag(const std::string& name, bool& value, const std::string& help);
  // An option naming one session's own folders (--out, --hulls): the stage's command only.
  template <class T>
  CLI::Option* SessionPath(const std::string& name, T& value, const std::string& help) {
    if (batch_) return nullptr;
    names_.insert(name);
    return cmd_->add_option(name, value, help);
  }
  bool batch() const { return batch_; }
  const std::set<std::string>& names() const { return names_; }  // the names added (unprefixed)

 private:
  std::string Names(const std::string& name) const;
  CLI::App* cmd_;
  std::string stage_;
  bool batch_;
  std::set<std::string> shared_;  // names another stage (or batch itself) also uses
  std::set<std::string> names_;
};

// Where a stage's warnings go while it runs (serialised by the caller); may be empty.
using StageWarning = std::function<void(const std::string&)>;

class StageCommand {
 public:
  virtual ~StageCommand() = default;
  virtual void AddOptions(StageOptions& options) = 0;
  // Checks the parsed options and builds the stage for one session. run: how the frames will be
  // run (a stage may share work among MPI ranks). Throws InputError naming what is wrong.
  virtual std::shared_ptr<FrameStage> Make(std::shared_ptr<const Session> session,
                                           const distributed::RunOptions& run, const StageWarning& warning) = 0;
};

struct StageRegistration {
  std::string name;  // "key", "carve", "track", "digest"
  std::string help;  // one line
  std::function<std::unique_ptr<StageCommand>()> make;
};
std::vector<StageRegistration>& StageRegistry();
const StageRegistration& FindStage(const std::string& name);  // throws InputError listing the stages
std::string StageNames();  // "carve, digest, key, track"

// The option names used by more than one registered stage, or also by `reserved` (batch's own).
std::set<std::string> SharedOptionNames(const std::set<std::string>& reserved);

struct StageRegistrar {
  StageRegistrar(const char* name, const char* help, std::function<std::unique_ptr<StageCommand>()> make) {
    StageRegistry().push_back({name, help, std::move(make)});
  }
};

}  // namespace hullcap::app

#define HULLCAP_STAGE(name, help, Class)                                            \
  static ::hullcap::app::StageRegistrar hullcap_stage_registrar_##name(#name, help, \
                                                                       [] { return std::make_unique<Class>(); })
