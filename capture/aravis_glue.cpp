// Aravis helpers and the application of a capture profile to one camera (capture/internal/aravis_glue.h).
#include "capture/internal/aravis_glue.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hullcap::capture::aravis {

std::string TakeError(GError** error) {
  if (!error || !*error) return "";
  std::string m = (*error)->message ? (*error)->message : "unknown error";
  g_clear_error(error);
  return m;
}

std::string BufferStatusName(ArvBufferStatus status) {
  switch (status) {
    case ARV_BUFFER_STATUS_SUCCESS: return "ok";
    case ARV_BUFFER_STATUS_CLEARED: return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT: return "timeout";
    case ARV_BUFFER_STATUS_MISSING_PACKETS: return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID: return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH: return "size mismatch";
    case ARV_BUFFER_STATUS_FILLING: return "filling";
    case ARV_BUFFER_STATUS_ABORTED: return "aborted";
    default: return "unknown status";
  }
}

namespace {
ArvGcFeatureNode* FeatureNode(ArvCamera* camera, const char* feature) {
  ArvGcNode* node = arv_device_get_feature(arv_camera_get_device(camera), feature);
  if (!node || !ARV_IS_GC_FEATURE_NODE(node)) return nullptr;
  return ARV_GC_FEATURE_NODE(node);
}

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}
}  // namespace

bool FeatureAvailable(ArvCamera* camera, const char* feature) {
  ArvGcFeatureNode* node = FeatureNode(camera, feature);
  if (!node) return false;
  GError* err = nullptr;
  const bool ok = arv_gc_feature_node_is_available(node, &err);
  TakeError(&err);
  return ok;
}

std::string FeatureText(ArvCamera* camera, const char* feature) {
  ArvGcFeatureNode* node = FeatureNode(camera, feature);
  if (!node) return "n/a";
  GError* err = nullptr;
  const char* v = arv_gc_feature_node_get_value_as_string(node, &err);
  if (!TakeError(&err).empty() || !v) return "n/a";
  return v;
}

std::string SetFeatureText(ArvCamera* camera, const std::string& feature, const std::string& value) {
  ArvGcFeatureNode* node = FeatureNode(camera, feature.c_str());
  if (!node) return "the camera lacks this feature";
  GError* err = nullptr;
  if (!arv_gc_feature_node_is_available(node, &err)) {
    const std::string e = TakeError(&err);
    return e.empty() ? "the feature is not available now" : e;
  }
  if (ARV_IS_GC_COMMAND(node)) {
    arv_gc_command_execute(ARV_GC_COMMAND(node), &err);
  } else {
    arv_gc_feature_node_set_value_from_string(node, value.c_str(), &err);
  }
  return TakeError(&err);
}

std::vector<std::string> AvailablePixelFormats(ArvCamera* camera) {
  std::vector<std::string> out;
  guint n = 0;
  GError* err = nullptr;
  const char** v = arv_camera_dup_available_pixel_formats_as_strings(camera, &n, &err);
  TakeError(&err);
  for (guint i = 0; v && i < n; ++i)
    if (v[i]) out.emplace_back(v[i]);
  g_free(v);
  return out;
}

std::vector<std::pair<std::string, std::string>> CurrentSettings(ArvCamera* camera) {
  std::vector<std::pair<std::string, std::string>> s;
  for (const char* f : {"PixelFormat", "Width", "Height", "OffsetX", "OffsetY"}) s.emplace_back(f, FeatureText(camera, f));
  s.emplace_back(FeatureAvailable(camera, "ExposureTime") ? "ExposureTime" : "ExposureTimeAbs",
                 FeatureText(camera, FeatureAvailable(camera, "ExposureTime") ? "ExposureTime" : "ExposureTimeAbs"));
  s.emplace_back(FeatureAvailable(camera, "Gain") ? "Gain" : "GainRaw",
                 FeatureText(camera, FeatureAvailable(camera, "Gain") ? "Gain" : "GainRaw"));
  GError* err = nullptr;
  const bool fr = arv_camera_is_frame_rate_available(camera, &err);
  TakeError(&err);
  if (fr) {
    const double rate = arv_camera_get_frame_rate(camera, &err);
    s.emplace_back("AcquisitionFrameRate", TakeError(&err).empty() ? Number(rate) : "n/a");
  } else {
    s.emplace_back("AcquisitionFrameRate", "n/a");
  }
  for (const char* f : {"TriggerSelector", "TriggerMode", "TriggerSource"}) s.emplace_back(f, FeatureText(camera, f));
  if (arv_camera_is_gv_device(camera)) {
    const guint ps = arv_camera_gv_get_packet_size(camera, &err);
    s.emplace_back("GevSCPSPacketSize", TakeError(&err).empty() ? std::to_string(ps) : "n/a");
  }
  return s;
}

void ApplyProfile(ArvCamera* camera, const CameraSpec& spec, const CaptureProfile& profile,
                  std::vector<FeatureReport>* reports, std::vector<std::string>* problems) {
  const std::string who = "camera " + spec.name + " (serial " + spec.serial + ")";
  auto report = [&](const std::string& feature, const std::string& requested, const std::string& applied,
                    const std::string& note, bool ok) {
    reports->push_back({spec.name, spec.serial, feature, requested, applied, note, ok});
  };
  auto problem = [&](const std::string& feature, const std::string& requested, const std::string& text) {
    problems->push_back(who + ": feature " + feature + ": " + text);
    report(feature, requested, "", text, false);
  };
  const auto ov_it = profile.cameras.find(spec.name);
  const CameraOverride* ov = ov_it == profile.cameras.end() ? nullptr : &ov_it->second;
  GError* err = nullptr;

  // Out-of-range values are errors, not silently clamped (or silently accepted by fake cameras).
  arv_device_set_range_check_policy(arv_camera_get_device(camera), ARV_RANGE_CHECK_POLICY_ENABLE);
  arv_camera_stop_acquisition(camera, &err);
  TakeError(&err);

  // Pixel format.
  const std::string pf = PixelFormatName(profile.pixel_format);
  const std::vector<std::string> formats = AvailablePixelFormats(camera);
  if (formats.empty()) {
    problem("PixelFormat", pf, "the camera lacks the feature");
  } else if (std::find(formats.begin(), formats.end(), pf) == formats.end()) {
    problem("PixelFormat", pf, "value '" + pf + "' is not offered (the camera offers " + Join(formats) + ")");
  } else {
    arv_camera_set_pixel_format_from_string(camera, pf.c_str(), &err);
    const std::string e = TakeError(&err);
    const std::string now = FeatureText(camera, "PixelFormat");
    if (!e.empty()) problem("PixelFormat", pf, "refused '" + pf + "': " + e);
    else if (now != pf) problem("PixelFormat", pf, "set to '" + pf + "' but reads back '" + now + "'");
    else report("PixelFormat", pf, now, "", true);
  }

  // Region of interest: the image must have the rig's size.
  const int w = profile.width ? profile.width : spec.width;
  const int h = profile.height ? profile.height : spec.height;
  arv_camera_set_region(camera, profile.offset_x, profile.offset_y, w, h, &err);
  const std::string region_error = TakeError(&err);
  gint rx = -1, ry = -1, rw = -1, rh = -1;
  arv_camera_get_region(camera, &rx, &ry, &rw, &rh, &err);
  TakeError(&err);
  const std::string requested_region = std::to_string(w) + "x" + std::to_string(h) + "+" +
                                       std::to_string(profile.offset_x) + "+" + std::to_string(profile.offset_y);
  const std::string got_region =
      std::to_string(rw) + "x" + std::to_string(rh) + "+" + std::to_string(rx) + "+" + std::to_string(ry);
  if (!region_error.empty()) problem("Width/Height/OffsetX/OffsetY", requested_region, "refused " + requested_region + ": " + region_error);
  else if (rw != w || rh != h || rx != profile.offset_x || ry != profile.offset_y)
    problem("Width/Height/OffsetX/OffsetY", requested_region, "set " + requested_region + " but reads back " + got_region);
  else report("Width/Height/OffsetX/OffsetY", requested_region, got_region, "", true);

  // Exposure: SFNC ExposureTime, or the camera API's fallback (ExposureTimeAbs on older cameras).
  const std::optional<double> exposure = ov && ov->exposure_us ? ov->exposure_us : profile.exposure_us;
  if (exposure) {
    const std::string req = Number(*exposure);
    if (FeatureAvailable(camera, "ExposureAuto")) SetFeatureText(camera, "ExposureAuto", "Off");
    std::string note;
    bool can = true;
    if (FeatureAvailable(camera, "ExposureTime")) {
      arv_camera_set_float(camera, "ExposureTime", *exposure, &err);
    } else if (arv_camera_is_exposure_time_available(camera, nullptr)) {
      note = FeatureAvailable(camera, "ExposureTimeAbs") ? "camera lacks ExposureTime; set through ExposureTimeAbs"
                                                         : "camera lacks ExposureTime; set through its own exposure feature";
      arv_camera_set_exposure_time(camera, *exposure, &err);
    } else {
      problem("ExposureTime", req, "the camera lacks ExposureTime and ExposureTimeAbs");
      can = false;
    }
    if (can) {
      const std::string e = TakeError(&err);
      if (!e.empty()) {
        problem("ExposureTime", req, "refused " + req + " us: " + e);
      } else {
        const double got = arv_camera_get_exposure_time(camera, &err);
        TakeError(&err);
        report("ExposureTime", req, Number(got), note, true);
      }
    }
  }
  // Gain: SFNC Gain (dB), or the camera API's fallback (GainRaw, camera units).
  {
    const std::optional<double> gain = ov && ov->gain ? ov->gain : profile.gain;
    if (gain) {
      const std::string req = Number(*gain);
      if (FeatureAvailable(camera, "GainAuto")) SetFeatureText(camera, "GainAuto", "Off");
      std::string note;
      bool can = true;
      if (FeatureAvailable(camera, "Gain")) {
        arv_camera_set_float(camera, "Gain", *gain, &err);
      } else if (arv_camera_is_gain_available(camera, nullptr)) {
        note = FeatureAvailable(camera, "GainRaw") ? "camera lacks Gain (dB); set GainRaw (camera units)"
                                                   : "camera lacks Gain; set through its own gain feature";
        arv_camera_set_gain(camera, *gain, &err);
      } else {
        problem("Gain", req, "the camera lacks Gain and GainRaw");
        can = false;
      }
      if (can) {
        const std::string e = TakeError(&err);
        if (!e.empty()) {
          problem("Gain", req, "refused " + req + ": " + e);
        } else {
          const double got = arv_camera_get_gain(camera, &err);
          TakeError(&err);
          report("Gain", req, Number(got), note, true);
        }
      }
    }
  }

  // Frame rate (free run) and triggers.
  const std::string rate = Number(profile.frame_rate);
  if (profile.trigger == TriggerMode::kFreeRun) {
    if (FeatureAvailable(camera, "TriggerMode")) {
      arv_camera_clear_triggers(camera, &err);
      const std::string e = TakeError(&err);
      if (!e.empty()) problem("TriggerMode", "Off", "cannot switch triggering off: " + e);
    }
    if (!arv_camera_is_frame_rate_available(camera, &err)) {
      TakeError(&err);
      problem("AcquisitionFrameRate", rate, "the camera lacks the feature; use trigger mode 'software' or 'line'");
    } else {
      arv_camera_set_frame_rate(camera, profile.frame_rate, &err);
      const std::string e = TakeError(&err);
      const double got = arv_camera_get_frame_rate(camera, &err);
      TakeError(&err);
      if (!e.empty()) problem("AcquisitionFrameRate", rate, "refused " + rate + " Hz: " + e);
      else if (std::fabs(got - profile.frame_rate) > 0.01 * profile.frame_rate)
        problem("AcquisitionFrameRate", rate, "set " + rate + " Hz but the camera runs at " + Number(got) + " Hz");
      else report("AcquisitionFrameRate", rate, Number(got), "", true);
    }
  } else {
    const bool software = profile.trigger == TriggerMode::kSoftware;
    const std::string source = software ? "Software" : profile.trigger_source;
    bool can = true;
    if (software && !arv_camera_is_software_trigger_supported(camera, &err)) {
      TakeError(&err);
      problem("TriggerSoftware", "Software", "the camera lacks software triggering");
      can = false;
    }
    if (can && !software) {
      guint n = 0;
      const char** v = arv_camera_dup_available_trigger_sources(camera, &n, &err);
      TakeError(&err);
      std::vector<std::string> sources;
      for (guint i = 0; v && i < n; ++i) sources.emplace_back(v[i]);
      g_free(v);
      if (std::find(sources.begin(), sources.end(), source) == sources.end()) {
        problem("TriggerSource", source,
                "value '" + source + "' is not offered (the camera offers " + (sources.empty() ? "none" : Join(sources)) + ")");
        can = false;
      }
    }
    if (can) {
      arv_camera_set_trigger(camera, source.c_str(), &err);
      const std::string e = TakeError(&err);
      if (!e.empty()) {
        problem("TriggerSource", source, "refused '" + source + "': " + e);
      } else {
        report("TriggerMode", "On", FeatureText(camera, "TriggerMode"), "", true);
        report("TriggerSource", source, FeatureText(camera, "TriggerSource"), "", true);
        if (!software && !profile.trigger_activation.empty()) {
          const std::string ea = SetFeatureText(camera, "TriggerActivation", profile.trigger_activation);
          if (!ea.empty()) problem("TriggerActivation", profile.trigger_activation, ea);
          else report("TriggerActivation", profile.trigger_activation, FeatureText(camera, "TriggerActivation"), "", true);
        }
      }
    }
  }

  // Extra features, the profile's first, then the camera's own.
  std::vector<std::pair<std::string, std::string>> extra = profile.features;
  if (ov) extra.insert(extra.end(), ov->features.begin(), ov->features.end());
  for (const auto& [feature, value] : extra) {
    const std::string e = SetFeatureText(camera, feature, value);
    if (!e.empty()) problem(feature, value, e == "the camera lacks this feature" ? e : "refused '" + value + "': " + e);
    else report(feature, value, FeatureText(camera, feature.c_str()), "", true);
  }

  // GigE Vision transport.
  if (arv_camera_is_gv_device(camera)) {
    if (profile.packet_size > 0) {
      arv_camera_gv_set_packet_size(camera, profile.packet_size, &err);
      const std::string e = TakeError(&err);
      const guint got = arv_camera_gv_get_packet_size(camera, &err);
      TakeError(&err);
      const std::string req = std::to_string(profile.packet_size);
      if (!e.empty()) problem("GevSCPSPacketSize", req, "refused " + req + " bytes: " + e);
      else if (int(got) != profile.packet_size) problem("GevSCPSPacketSize", req, "set " + req + " but reads back " + std::to_string(got));
      else report("GevSCPSPacketSize", req, std::to_string(got), "", true);
    } else if (profile.packet_size == -1) {
      const guint got = arv_camera_gv_auto_packet_size(camera, &err);
      const std::string e = TakeError(&err);
      if (!e.empty()) problem("GevSCPSPacketSize", "negotiate", "negotiation failed: " + e);
      else report("GevSCPSPacketSize", "negotiate", std::to_string(got), "negotiated", true);
    }
    if (profile.packet_delay_ns >= 0) {
      arv_camera_gv_set_packet_delay(camera, profile.packet_delay_ns, &err);
      const std::string e = TakeError(&err);
      if (!e.empty()) problem("GevSCPD", std::to_string(profile.packet_delay_ns), "refused: " + e);
      else report("GevSCPD", std::to_string(profile.packet_delay_ns), std::to_string(arv_camera_gv_get_packet_delay(camera, nullptr)), "", true);
    }
    arv_camera_gv_set_stream_options(camera, profile.packet_socket ? ARV_GV_STREAM_OPTION_NONE
                                                                   : ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
  }
}

void ConfigureGvStream(ArvStream* stream, const CaptureProfile& profile) {
  if (!ARV_IS_GV_STREAM(stream)) return;
  g_object_set(stream, "packet-resend",
               profile.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
  if (profile.socket_buffer_bytes > 0)
    g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                 gint(profile.socket_buffer_bytes), nullptr);
  else
    g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
  if (profile.frame_retention_ms > 0)
    g_object_set(stream, "frame-retention", guint(profile.frame_retention_ms * 1000.0), nullptr);
}

}  // namespace hullcap::capture::aravis
