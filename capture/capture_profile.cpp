#include "capture/capture_profile.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "rigs/rig.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

namespace hullcap::capture {
using ojson = nlohmann::ordered_json;

const char* TriggerModeName(TriggerMode m) {
  switch (m) {
    case TriggerMode::kFreeRun: return "free_run";
    case TriggerMode::kSoftware: return "software";
    case TriggerMode::kLine: return "line";
  }
  return "free_run";
}

const char* GroupingName(Grouping g) {
  switch (g) {
    case Grouping::kAuto: return "auto";
    case Grouping::kTimestamp: return "timestamp";
    case Grouping::kTrigger: return "trigger";
  }
  return "auto";
}

const char* TimestampClockName(TimestampClock c) { return c == TimestampClock::kCamera ? "camera" : "host"; }

std::string CaptureProfile::Check() const {
  if (width < 0 || height < 0) return "width and height must be 0 (the rig's size) or positive";
  if (offset_x < 0 || offset_y < 0) return "offset_x and offset_y must not be negative";
  if (exposure_us && !(*exposure_us > 0)) return "exposure_us must be positive";
  if (gain && !std::isfinite(*gain)) return "gain must be a finite number";
  if (!(frame_rate > 0 && frame_rate <= 1000)) return "frame_rate must be in (0, 1000] Hz";
  if (trigger == TriggerMode::kLine && trigger_source.empty()) return "trigger_source must name a line for trigger 'line'";
  if (packet_size < -1 || (packet_size > 0 && packet_size < 576) || packet_size > 16384)
    return "gige.packet_size must be 0 (leave), -1 (negotiate) or 576..16384 bytes";
  if (socket_buffer_bytes < 0) return "gige.socket_buffer_bytes must not be negative";
  if (frame_retention_ms < 0) return "gige.frame_retention_ms must not be negative";
  if (buffers_per_camera < 2 || buffers_per_camera > 256) return "buffers_per_camera must be in 2..256";
  if (!(group_window > 0 && group_window <= 0.5)) return "framesets.window must be in (0, 0.5] (a fraction of the frame period)";
  if (!(frameset_timeout_ms > 0)) return "framesets.timeout_ms must be positive";
  for (const auto& [name, o] : cameras) {
    if (o.exposure_us && !(*o.exposure_us > 0)) return "cameras." + name + ".exposure_us must be positive";
    if (o.gain && !std::isfinite(*o.gain)) return "cameras." + name + ".gain must be a finite number";
  }
  return "";
}

std::string CaptureProfile::CheckAgainstRig(const Rig& rig) const {
  for (const Camera& c : rig.cameras) {
    const int w = width ? width : c.width, h = height ? height : c.height;
    if (w != c.width || h != c.height)
      return "profile '" + name + "' sets " + std::to_string(w) + "x" + std::to_string(h) + " but rig camera " + c.name +
             " is " + std::to_string(c.width) + "x" + std::to_string(c.height) +
             " (recorded frames must have the rig's size; set width and height to 0)";
    if (IsBayer(pixel_format) && (w % 2 || h % 2))
      return "camera " + c.name + ": a Bayer pixel format needs an even width and height";
  }
  for (const auto& [name, o] : cameras)
    if (rig.FindCamera(name) < 0) return "profile field cameras." + name + " names a camera the rig does not have";
  return "";
}

Grouping CaptureProfile::EffectiveGrouping(bool simulated) const {
  if (grouping != Grouping::kAuto) return grouping;
  if (simulated || trigger == TriggerMode::kSoftware) return Grouping::kTrigger;
  return Grouping::kTimestamp;
}

namespace {
std::string ValueText(const ojson& v, const std::string& where) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    std::ostringstream ss;
    ss.precision(17);
    ss << v.get<double>();
    return ss.str();
  }
  throw InputError(where + " must be a string, number or boolean");
}

ojson ValueJson(const std::string& text) {
  // Numbers and booleans are written back as such, so a saved profile reads like the original.
  if (text == "true") return true;
  if (text == "false") return false;
  char* end = nullptr;
  const long long i = std::strtoll(text.c_str(), &end, 10);
  if (!text.empty() && end && *end == '\0') return i;
  const double d = std::strtod(text.c_str(), &end);
  if (!text.empty() && end && *end == '\0') return d;
  return text;
}

template <typename T>
T Get(const ojson& doc, const char* key, const T& def, const std::string& source) {
  if (!doc.contains(key)) return def;
  try {
    return doc.at(key).get<T>();
  } catch (const ojson::exception&) {
    throw InputError(source + ": field '" + key + "' has the wrong type");
  }
}

std::optional<double> GetOptional(const ojson& doc, const char* key, const std::string& source) {
  if (!doc.contains(key) || doc.at(key).is_null()) return std::nullopt;
  if (!doc.at(key).is_number()) throw InputError(source + ": field '" + key + "' must be a number");
  return doc.at(key).get<double>();
}

std::vector<std::pair<std::string, std::string>> GetFeatures(const ojson& doc, const std::string& where) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!doc.contains("features")) return out;
  const ojson& f = doc.at("features");
  if (!f.is_object()) throw InputError(where + ": field 'features' must be an object of \"Feature\": value");
  for (auto it = f.begin(); it != f.end(); ++it)
    out.emplace_back(it.key(), ValueText(it.value(), where + ": feature '" + it.key() + "'"));
  return out;
}
}  // namespace

CaptureProfile ParseCaptureProfile(const std::string& text, const std::string& source) {
  ojson doc;
  try {
    doc = ojson::parse(text);
  } catch (const ojson::exception& e) {
    throw InputError(source + " is not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object()) throw InputError(source + " must hold a JSON object");
  if (doc.contains("format") && doc.at("format") != "hullcap-capture-profile/1")
    throw InputError(source + ": field 'format' must be \"hullcap-capture-profile/1\"");
  CaptureProfile p;
  p.name = Get<std::string>(doc, "name", p.name, source);
  const std::string pf = Get<std::string>(doc, "pixel_format", PixelFormatName(p.pixel_format), source);
  if (!ParsePixelFormat(pf, &p.pixel_format))
    throw InputError(source + ": field 'pixel_format' is \"" + pf + "\"; expected one of " + PixelFormatList());
  p.width = Get<int>(doc, "width", p.width, source);
  p.height = Get<int>(doc, "height", p.height, source);
  p.offset_x = Get<int>(doc, "offset_x", p.offset_x, source);
  p.offset_y = Get<int>(doc, "offset_y", p.offset_y, source);
  p.exposure_us = GetOptional(doc, "exposure_us", source);
  p.gain = GetOptional(doc, "gain", source);
  p.frame_rate = Get<double>(doc, "frame_rate", p.frame_rate, source);
  if (doc.contains("trigger")) {
    const ojson& t = doc.at("trigger");
    if (!t.is_object()) throw InputError(source + ": field 'trigger' must be an object {\"mode\": ...}");
    const std::string mode = Get<std::string>(t, "mode", "free_run", source + ": trigger");
    if (mode == "free_run") p.trigger = TriggerMode::kFreeRun;
    else if (mode == "software") p.trigger = TriggerMode::kSoftware;
    else if (mode == "line") p.trigger = TriggerMode::kLine;
    else throw InputError(source + ": field 'trigger.mode' is \"" + mode + "\"; expected \"free_run\", \"software\" or \"line\"");
    p.trigger_source = Get<std::string>(t, "source", p.trigger_source, source + ": trigger");
    p.trigger_activation = Get<std::string>(t, "activation", p.trigger_activation, source + ": trigger");
  }
  p.features = GetFeatures(doc, source);
  if (doc.contains("cameras")) {
    const ojson& cams = doc.at("cameras");
    if (!cams.is_object()) throw InputError(source + ": field 'cameras' must be an object keyed by camera name");
    for (auto it = cams.begin(); it != cams.end(); ++it) {
      const std::string where = source + ": cameras." + it.key();
      if (!it.value().is_object()) throw InputError(where + " must be an object");
      CameraOverride o;
      o.exposure_us = GetOptional(it.value(), "exposure_us", where);
      o.gain = GetOptional(it.value(), "gain", where);
      o.features = GetFeatures(it.value(), where);
      p.cameras[it.key()] = o;
    }
  }
  if (doc.contains("gige")) {
    const ojson& g = doc.at("gige");
    const std::string where = source + ": gige";
    if (!g.is_object()) throw InputError(where + " must be an object");
    p.packet_size = Get<int>(g, "packet_size", p.packet_size, where);
    p.packet_delay_ns = Get<int>(g, "packet_delay_ns", p.packet_delay_ns, where);
    p.socket_buffer_bytes = Get<int>(g, "socket_buffer_bytes", p.socket_buffer_bytes, where);
    p.packet_resend = Get<bool>(g, "packet_resend", p.packet_resend, where);
    p.packet_socket = Get<bool>(g, "packet_socket", p.packet_socket, where);
    p.frame_retention_ms = Get<double>(g, "frame_retention_ms", p.frame_retention_ms, where);
  }
  p.buffers_per_camera = Get<int>(doc, "buffers_per_camera", p.buffers_per_camera, source);
  if (doc.contains("framesets")) {
    const ojson& s = doc.at("framesets");
    const std::string where = source + ": framesets";
    if (!s.is_object()) throw InputError(where + " must be an object");
    const std::string g = Get<std::string>(s, "grouping", GroupingName(p.grouping), where);
    if (g == "auto") p.grouping = Grouping::kAuto;
    else if (g == "timestamp") p.grouping = Grouping::kTimestamp;
    else if (g == "trigger") p.grouping = Grouping::kTrigger;
    else throw InputError(where + ": field 'grouping' is \"" + g + "\"; expected \"auto\", \"timestamp\" or \"trigger\"");
    const std::string c = Get<std::string>(s, "clock", TimestampClockName(p.clock), where);
    if (c == "camera") p.clock = TimestampClock::kCamera;
    else if (c == "host") p.clock = TimestampClock::kHost;
    else throw InputError(where + ": field 'clock' is \"" + c + "\"; expected \"camera\" or \"host\"");
    p.group_window = Get<double>(s, "window", p.group_window, where);
    p.frameset_timeout_ms = Get<double>(s, "timeout_ms", p.frameset_timeout_ms, where);
    p.keep_incomplete = Get<bool>(s, "keep_incomplete", p.keep_incomplete, where);
    p.lock_step = Get<bool>(s, "lock_step", p.lock_step, where);
  }
  const std::string problem = p.Check();
  if (!problem.empty()) throw InputError(source + ": " + problem);
  return p;
}

CaptureProfile LoadCaptureProfile(const std::string& path) { return ParseCaptureProfile(ReadFile(path), path); }

std::string CaptureProfileToJson(const CaptureProfile& p) {
  ojson doc;
  doc["format"] = "hullcap-capture-profile/1";
  doc["name"] = p.name;
  doc["pixel_format"] = PixelFormatName(p.pixel_format);
  doc["width"] = p.width;
  doc["height"] = p.height;
  doc["offset_x"] = p.offset_x;
  doc["offset_y"] = p.offset_y;
  if (p.exposure_us) doc["exposure_us"] = *p.exposure_us;
  if (p.gain) doc["gain"] = *p.gain;
  doc["frame_rate"] = p.frame_rate;
  doc["trigger"] = {{"mode", TriggerModeName(p.trigger)},
                    {"source", p.trigger_source},
                    {"activation", p.trigger_activation}};
  ojson features = ojson::object();
  for (const auto& [k, v] : p.features) features[k] = ValueJson(v);
  doc["features"] = features;
  ojson cams = ojson::object();
  for (const auto& [name, o] : p.cameras) {
    ojson c = ojson::object();
    if (o.exposure_us) c["exposure_us"] = *o.exposure_us;
    if (o.gain) c["gain"] = *o.gain;
    if (!o.features.empty()) {
      ojson f = ojson::object();
      for (const auto& [k, v] : o.features) f[k] = ValueJson(v);
      c["features"] = f;
    }
    cams[name] = c;
  }
  doc["cameras"] = cams;
  doc["gige"] = {{"packet_size", p.packet_size},
                 {"packet_delay_ns", p.packet_delay_ns},
                 {"socket_buffer_bytes", p.socket_buffer_bytes},
                 {"packet_resend", p.packet_resend},
                 {"packet_socket", p.packet_socket},
                 {"frame_retention_ms", p.frame_retention_ms}};
  doc["buffers_per_camera"] = p.buffers_per_camera;
  doc["framesets"] = {{"grouping", GroupingName(p.grouping)},
                      {"clock", TimestampClockName(p.clock)},
                      {"window", p.group_window},
                      {"timeout_ms", p.frameset_timeout_ms},
                      {"keep_incomplete", p.keep_incomplete},
                      {"lock_step", p.lock_step}};
  return doc.dump(2) + "\n";
}

void SaveCaptureProfile(const CaptureProfile& profile, const std::string& path) {
  WriteFileAtomically(path, CaptureProfileToJson(profile));
}

}  // namespace hullcap::capture
