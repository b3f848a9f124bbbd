// hullcap devices: the cameras that answer discovery (or the simulated studio's in-process fake
// cameras) with model, serial, address, pixel formats and current settings; with --rig, which
// device is which rig camera, naming every rig camera that was not found.
#include "studio_app/commands.h"

#include "studio_app/app_data_dir.h"

#include "capture/devices.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "rigs/ring_rig.h"

#include <cstdio>
#include <memory>

namespace hullcap::app {

namespace {
struct DevicesArgs {
  std::string rig;
  bool simulated = false;
  bool brief = false;
};

void Print(const capture::DeviceDescription& d, bool brief) {
  const capture::DeviceInfo& i = d.info;
  std::printf("%-14s %s %s  (%s %s)  id %s\n", i.serial.c_str(), i.vendor.c_str(), i.model.c_str(),
              i.protocol.c_str(), i.address.c_str(), i.id.c_str());
  if (!d.error.empty()) {
    std::printf("  %s\n", d.error.c_str());
    return;
  }
  if (brief) return;
  std::string formats;
  for (const std::string& f : d.pixel_formats) formats += (formats.empty() ? "" : ", ") + f;
  std::printf("  pixel formats: %s\n", formats.empty() ? "none reported" : formats.c_str());
  std::string settings;
  for (const auto& [k, v] : d.settings) settings += "  " + k + "=" + v;
  std::printf(" %s\n", settings.c_str());
}

void Run(const DevicesArgs& a) {
  Rig rig;
  const bool have_rig = !a.rig.empty();
  if (have_rig) rig = LoadRig(ResolveRigFile(a.rig, "--rig"));
  std::vector<capture::DeviceDescription> descriptions;
  std::vector<capture::DeviceInfo> infos;
  if (a.simulated) {
    if (!have_rig) {
      RingRigOptions ro;
      ro.name = "studio16_640x480";
      ro.width = 640;
      ro.height = 480;
      rig = MakeRingRig(ro);
    }
    std::vector<std::string> serials;
    for (const Camera& c : rig.cameras) serials.push_back(c.serial.empty() ? c.name : c.serial);
    descriptions = capture::DescribeSimulatedDevices(serials);
    for (const auto& d : descriptions) infos.push_back(d.info);
    std::printf("%zu simulated cameras (in-process Aravis fake cameras of the simulated studio)\n", descriptions.size());
  } else {
    infos = capture::DiscoverDevices();
    std::printf("%zu cameras answered discovery\n", infos.size());
    for (const auto& i : infos) {
      if (a.brief) {
        capture::DeviceDescription d;
        d.info = i;
        descriptions.push_back(d);
      } else {
        descriptions.push_back(capture::DescribeDevice(i.id));
      }
    }
  }
  for (const auto& d : descriptions) Print(d, a.brief);
  if (!have_rig && !a.simulated) return;

  const capture::RigDeviceMatch m = capture::MatchRig(rig, infos);
  std::printf("\nrig '%s': %zu of %d cameras found\n", rig.name.c_str(), m.found.size(), rig.CameraCount());
  for (const auto& [name, d] : m.found)
    std::printf("  %-10s -> %-14s %s\n", name.c_str(), d.serial.c_str(), d.address.c_str());
  for (const auto& d : m.unassigned)
    std::printf("  (not in the rig) %-14s %s %s\n", d.serial.c_str(), d.model.c_str(), d.address.c_str());
  const std::string missing = m.MissingSentence(rig.name);
  if (!missing.empty()) throw InputError(missing);
}

void AddDevicesCommand(CLI::App& app) {
  auto a = std::make_shared<DevicesArgs>();
  auto* cmd = app.add_subcommand("devices", "List cameras: model, serial, address, pixel formats, current settings");
  cmd->add_option("--rig", a->rig, "Rig file or preset name: map its cameras to devices by serial and name the missing ones");
  cmd->add_flag("--simulated", a->simulated, "The simulated studio's in-process fake cameras (serials of --rig)");
  cmd->add_flag("--brief", a->brief, "Only what discovery says (do not open the cameras)");
  cmd->callback([a] { Run(*a); });
}

}  // namespace

HULLCAP_COMMAND(devices, AddDevicesCommand);

}  // namespace hullcap::app
