// Fuzz target: `hullcap --config FILE` config files (TOML, one [<command>] section per command, read
// by CLI11's config parser as studio_app/main.cpp sets it up). The app here has the option kinds the
// real commands use (numbers, strings, flags, a comma-delimited list), named like `carve` and `key`.
// Contract: the file is applied or refused with a CLI::ParseError (the config, file and conversion
// errors main.cpp turns into a sentence and exit code 2); nothing else may escape.
#include "tests/fuzz/fuzz_support.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace {

struct Options {
  std::string session, carver = "octree", out, options_file;
  double voxel = 0.01, threshold = 0;
  int tolerate = 0, min_views = 0, first = -1, count = -1, preview_every = 0;
  bool obj = false, no_mesh = false, no_auto_tune = false;
  std::vector<std::string> cameras;
};

void AddCommands(CLI::App& app, Options& o) {
  CLI::App* carve = app.add_subcommand("carve", "");
  carve->add_option("session", o.session, "")->required();
  carve->add_option("--voxel", o.voxel, "")->capture_default_str();
  carve->add_option("--tolerate", o.tolerate, "")->capture_default_str();
  carve->add_option("--min-views", o.min_views, "");
  carve->add_option("--carver", o.carver, "");
  carve->add_option("--first", o.first, "");
  carve->add_option("--count", o.count, "");
  carve->add_option("--out", o.out, "");
  carve->add_flag("--obj", o.obj, "");
  carve->add_flag("--no-mesh", o.no_mesh, "");
  CLI::App* key = app.add_subcommand("key", "");
  key->add_option("session", o.session, "");
  key->add_option("--options", o.options_file, "");
  key->add_option("--threshold", o.threshold, "");
  key->add_flag("--no-auto-tune", o.no_auto_tune, "");
  key->add_option("--preview-every", o.preview_every, "");
  key->add_option("--cameras", o.cameras, "")->delimiter(',');
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hullcap::fuzz::WriteScratchFile("studio.toml", data, size);
  for (const char* command : {"carve", "key"}) {
    CLI::App app{"hullcap"};
    app.require_subcommand(1);
    app.set_config("--config", "", "");
    app.allow_config_extras(CLI::config_extras_mode::error);
    Options o;
    AddCommands(app, o);
    // As main.cpp passes them: the config option first, the whole list reversed (CLI11's order).
    std::vector<std::string> args = {"--config", path, command, "S"};
    std::reverse(args.begin(), args.end());
    try {
      app.parse(args);
    } catch (const CLI::ParseError&) {
    }
  }
  return 0;
}
