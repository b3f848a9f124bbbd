#include "studio_app/commands.h"

#include "rigs/input_error.h"

#include <algorithm>
#include <iostream>

namespace hullcap::app {
std::vector<CommandRegistration>& CommandRegistry() {
  static std::vector<CommandRegistration> registry;
  return registry;
}
}  // namespace hullcap::app

int main(int argc, char** argv) {
  CLI::App app{"hullcap - markerless volumetric capture studio"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hullcap 0.1.0");
  auto commands = hullcap::app::CommandRegistry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& c : commands) c.add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const hullcap::InputError& e) {
    std::cerr << "hullcap: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "hullcap: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
