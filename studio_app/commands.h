// The hullcap subcommands. Each lives in cmd_<name>.cpp and registers itself on the CLI11 app;
// commands are thin: parse options, check paths, call one module function, write what they used.
#pragma once

#include <CLI/CLI.hpp>

namespace hullcap::app {

void RegisterRigCommand(CLI::App& app);
void RegisterDemoCommand(CLI::App& app);

}  // namespace hullcap::app
