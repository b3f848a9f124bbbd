#include "studio_app/commands.h"

#include "rigs/input_error.h"

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"hullcap - markerless volumetric capture studio"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hullcap 0.1.0");
  hullcap::app::RegisterRigCommand(app);
  hullcap::app::RegisterDemoCommand(app);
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
