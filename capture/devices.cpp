#include "capture/devices.h"

#include "capture/internal/aravis_glue.h"
#include "rigs/rig.h"

#include <set>

namespace hullcap::capture {

namespace {
std::string Str(const char* s) { return s ? s : ""; }

DeviceDescription Describe(ArvCamera* camera, DeviceInfo info) {
  DeviceDescription d;
  GError* err = nullptr;
  if (info.vendor.empty()) info.vendor = Str(arv_camera_get_vendor_name(camera, &err));
  aravis::TakeError(&err);
  if (info.model.empty()) info.model = Str(arv_camera_get_model_name(camera, &err));
  aravis::TakeError(&err);
  if (info.serial.empty()) info.serial = Str(arv_camera_get_device_serial_number(camera, &err));
  aravis::TakeError(&err);
  d.info = info;
  d.pixel_formats = aravis::AvailablePixelFormats(camera);
  d.settings = aravis::CurrentSettings(camera);
  return d;
}
}  // namespace

std::vector<DeviceInfo> DiscoverDevices() {
  arv_update_device_list();
  std::vector<DeviceInfo> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i)
    out.push_back({Str(arv_get_device_id(i)), Str(arv_get_device_vendor(i)), Str(arv_get_device_model(i)),
                   Str(arv_get_device_serial_nbr(i)), Str(arv_get_device_address(i)), Str(arv_get_device_protocol(i))});
  return out;
}

DeviceDescription DescribeDevice(const std::string& device_id) {
  GError* err = nullptr;
  ArvCamera* camera = arv_camera_new(device_id.c_str(), &err);
  if (!camera) {
    DeviceDescription d;
    d.info.id = device_id;
    d.error = "cannot open camera '" + device_id + "': " + aravis::TakeError(&err);
    return d;
  }
  DeviceInfo info;
  info.id = device_id;
  // Discovery knows the address and protocol; look them up again rather than guess.
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i)
    if (Str(arv_get_device_id(i)) == device_id || Str(arv_get_device_address(i)) == device_id) {
      info = {Str(arv_get_device_id(i)), Str(arv_get_device_vendor(i)), Str(arv_get_device_model(i)),
              Str(arv_get_device_serial_nbr(i)), Str(arv_get_device_address(i)), Str(arv_get_device_protocol(i))};
      break;
    }
  DeviceDescription d = Describe(camera, info);
  g_object_unref(camera);
  return d;
}

std::vector<DeviceDescription> DescribeSimulatedDevices(const std::vector<std::string>& serials) {
  std::vector<DeviceDescription> out;
  for (const std::string& serial : serials) {
    GError* err = nullptr;
    ArvDevice* device = arv_fake_device_new(serial.c_str(), &err);
    DeviceInfo info{"simulated:" + serial, "", "", serial, "in-process", "Fake"};
    if (!device) {
      DeviceDescription d;
      d.info = info;
      d.error = "cannot create simulated camera '" + serial + "': " + aravis::TakeError(&err);
      out.push_back(d);
      continue;
    }
    ArvCamera* camera = arv_camera_new_with_device(device, &err);
    if (!camera) {
      DeviceDescription d;
      d.info = info;
      d.error = "cannot open simulated camera '" + serial + "': " + aravis::TakeError(&err);
      out.push_back(d);
    } else {
      out.push_back(Describe(camera, info));
      g_object_unref(camera);
    }
    g_object_unref(device);
  }
  return out;
}

std::string RigDeviceMatch::MissingSentence(const std::string& rig_name) const {
  if (missing.empty()) return "";
  std::string s = std::to_string(missing.size()) + (missing.size() == 1 ? " camera" : " cameras") + " of rig '" +
                  rig_name + "' " + (missing.size() == 1 ? "was" : "were") + " not found: ";
  for (std::size_t i = 0; i < missing.size(); ++i)
    s += (i ? ", " : "") + missing[i].first + " (serial " + missing[i].second + ")";
  return s;
}

RigDeviceMatch MatchRig(const Rig& rig, const std::vector<DeviceInfo>& devices) {
  RigDeviceMatch m;
  std::set<std::size_t> used;
  for (const Camera& c : rig.cameras) {
    bool found = false;
    for (std::size_t i = 0; i < devices.size() && !found; ++i)
      if (!c.serial.empty() && devices[i].serial == c.serial) {
        m.found.emplace_back(c.name, devices[i]);
        used.insert(i);
        found = true;
      }
    if (!found) m.missing.emplace_back(c.name, c.serial.empty() ? "none given" : c.serial);
  }
  for (std::size_t i = 0; i < devices.size(); ++i)
    if (!used.count(i)) m.unassigned.push_back(devices[i]);
  return m;
}

}  // namespace hullcap::capture
