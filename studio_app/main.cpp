#include "studio_app/commands.h"

#include "studio_app/build_info.h"

#include "common/disk_full_error.h"
#include "common/heap_reuse.h"
#include "common/input_error.h"

#include <algorithm>
#include <iostream>

namespace hullcap::app {
std::vector<CommandRegistration>& CommandRegistry() {
  static std::vector<CommandRegistration> registry;
  return registry;
}
}  // namespace hullcap::app

namespace {

// `--config FILE` may follow the command (`hullcap carve S --config studio.toml`); the parser reads
// it as an option of the whole program, so it is moved in front of the command.
std::vector<std::string> ConfigFirst(int argc, char** argv, std::string* file) {
  std::vector<std::string> config, rest;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config.push_back(a);
      config.push_back(argv[++i]);
      *file = config.back();
    } else if (a.rfind("--config=", 0) == 0) {
      config.push_back(a);
      *file = a.substr(9);
    } else {
      rest.push_back(a);
    }
  }
  config.insert(config.end(), rest.begin(), rest.end());
  std::reverse(config.begin(), config.end());  // CLI11 takes the arguments in reverse order
  return config;
}

// CLI11 says "INI was not able to parse carve.voxl"; an operator needs the file and the option.
std::string ConfigErrorSentence(const std::string& what, const std::string& file) {
  const std::string marker = "not able to parse ";
  const auto at = what.find(marker);
  if (at == std::string::npos) return "the config file " + file + ": " + what;
  const std::string key = what.substr(at + marker.size());
  const auto dot = key.find('.');
  if (dot == std::string::npos)
    return "the config file " + file + " sets '" + key + "' outside a [command] section; put it under the command it is for, e.g. [carve].";
  return "the config file " + file + " sets '" + key.substr(dot + 1) + "', which is not an option of 'hullcap " +
         key.substr(0, dot) + "' (see hullcap " + key.substr(0, dot) + " --help).";
}

}  // namespace

int main(int argc, char** argv) {
  hullcap::KeepFreedMemoryForReuse();  // per-frame buffers reused, not zero-faulted again each frame
  CLI::App app{"hullcap - markerless volumetric capture studio"};
  app.require_subcommand(1);
  app.set_version_flag("--version", hullcap::app::VersionLine(), "Print the version and the git commit it was built from");
  app.set_config("--config", "",
                 "Options from a TOML file: one [<command>] section per command, keys named like its long options "
                 "(given on the command line, an option wins)");
  app.allow_config_extras(CLI::config_extras_mode::error);
  auto commands = hullcap::app::CommandRegistry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& c : commands) c.add(app);
  std::string config_file;
  std::vector<std::string> args = ConfigFirst(argc, argv, &config_file);
  try {
    app.parse(args);
  } catch (const CLI::ConfigError& e) {
    std::cerr << "hullcap: " << ConfigErrorSentence(e.what(), config_file) << "\n";
    return 2;
  } catch (const CLI::FileError& e) {
    std::cerr << "hullcap: the config file " << config_file << " cannot be read (missing or not readable).\n";
    return 2;
  } catch (const CLI::ParseError& e) {
    // Help and version (0) and a command's own exit code (CLI::RuntimeError, e.g. 3 for an unusable
    // scan) stay; every wrong command line (an unknown option, a missing or malformed value) is a
    // refusal like any other: 2.
    const int code = app.exit(e);
    if (code == 0 || dynamic_cast<const CLI::RuntimeError*>(&e) != nullptr) return code;
    return 2;
  } catch (const hullcap::DiskFullError& e) {
    // Every file is written whole or not at all (common/atomic_file.h): nothing finished is lost.
    const std::string said = e.what();
    std::cerr << "hullcap: " << said;
    if (said.find("Free some space") == std::string::npos)
      std::cerr << ". The disk is full; what was finished is kept. Free some space and run the same command again.";
    std::cerr << "\n";
    return 2;
  } catch (const hullcap::InputError& e) {
    std::cerr << "hullcap: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hullcap: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
