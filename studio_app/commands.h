// The hullcap subcommands. Each lives in its own cmd_<name>.cpp and registers itself with
// HULLCAP_COMMAND, so adding a command touches no other file. Commands are thin: parse options,
// check paths, call module functions, print a summary, write the options they used next to outputs.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace hullcap::app {

struct CommandRegistration {
  std::string name;                      // sorts the --help listing
  std::function<void(CLI::App&)> add;    // adds the subcommand to the app
};
std::vector<CommandRegistration>& CommandRegistry();

struct CommandRegistrar {
  CommandRegistrar(const char* name, std::function<void(CLI::App&)> add) {
    CommandRegistry().push_back({name, std::move(add)});
  }
};

}  // namespace hullcap::app

#define HULLCAP_COMMAND(name, fn) \
  static ::hullcap::app::CommandRegistrar hullcap_command_registrar_##name(#name, fn)
