// Camera discovery and description: what `hullcap devices` lists.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace hullcap {
struct Rig;
}

namespace hullcap::capture {

struct DeviceInfo {
  std::string id;        // Aravis device id (opens the camera)
  std::string vendor;
  std::string model;
  std::string serial;
  std::string address;   // IP address for GigE Vision
  std::string protocol;  // "GigEVision", "USB3Vision", "Fake"
};

struct DeviceDescription {
  DeviceInfo info;
  std::vector<std::string> pixel_formats;                   // offered by the camera
  std::vector<std::pair<std::string, std::string>> settings;  // current values, "n/a" when unreadable
  std::string error;  // non-empty when the camera could not be opened
};

// Every camera that answers discovery (GigE Vision broadcast, USB3 Vision).
std::vector<DeviceInfo> DiscoverDevices();
// Opens a camera by device id or address and reads its pixel formats and current settings.
DeviceDescription DescribeDevice(const std::string& device_id);
// The same for in-process Aravis fake cameras with these serials (the simulated studio).
std::vector<DeviceDescription> DescribeSimulatedDevices(const std::vector<std::string>& serials);

struct RigDeviceMatch {
  std::vector<std::pair<std::string, DeviceInfo>> found;       // rig camera name -> device
  std::vector<std::pair<std::string, std::string>> missing;    // rig camera name, serial
  std::vector<DeviceInfo> unassigned;                          // discovered, not in the rig
  // Empty when every rig camera was found, else "2 cameras of rig 'studio16' were not found:
  // cam03 (serial HC16-0003), cam11 (serial HC16-0011)".
  std::string MissingSentence(const std::string& rig_name) const;
};
RigDeviceMatch MatchRig(const Rig& rig, const std::vector<DeviceInfo>& devices);

}  // namespace hullcap::capture
