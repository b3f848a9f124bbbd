#include "capture/keying/keyer_options.h"

#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

namespace hullcap::keying {
using ojson = nlohmann::ordered_json;

namespace {
std::string Field(const std::string& group, const std::string& name, const std::string& rule) {
  return "keyer option " + group + "." + name + " " + rule;
}
bool Finite(double v) { return std::isfinite(v); }
}  // namespace

std::string ChromaKeyOptions::Check() const {
  if (!Finite(hue_centre_deg) || hue_centre_deg < 0 || hue_centre_deg >= 360)
    return Field("chroma", "hue_centre_deg", "must be in [0, 360) degrees");
  if (!Finite(hue_half_width_deg) || hue_half_width_deg <= 0 || hue_half_width_deg > 90)
    return Field("chroma", "hue_half_width_deg", "must be in (0, 90] degrees");
  if (!Finite(saturation_min) || saturation_min < 0 || saturation_min >= 1)
    return Field("chroma", "saturation_min", "must be in [0, 1)");
  if (!Finite(value_min) || value_min < 0 || value_min >= 1) return Field("chroma", "value_min", "must be in [0, 1)");
  return "";
}

std::string StatisticalOptions::Check() const {
  if (min_clean_plates < 1) return Field("stat", "min_clean_plates", "must be at least 1");
  if (!Finite(threshold) || threshold < 1 || threshold > 50) return Field("stat", "threshold", "must be in [1, 50] sigmas");
  if (!Finite(sigma_floor) || sigma_floor < 0.25 || sigma_floor > 30)
    return Field("stat", "sigma_floor", "must be in [0.25, 30] levels");
  if (!Finite(near_threshold) || near_threshold < threshold || near_threshold > 200)
    return Field("stat", "near_threshold", "must be between stat.threshold and 200 sigmas");
  if (threshold * sigma_floor > 120) return Field("stat", "threshold", "times stat.sigma_floor must stay below 120 levels");
  if (sigma_pool_radius < 0 || sigma_pool_radius > 15) return Field("stat", "sigma_pool_radius", "must be in [0, 15] pixels");
  if (!Finite(noise_gain) || noise_gain < 0.5 || noise_gain > 10) return Field("stat", "noise_gain", "must be in [0.5, 10]");
  return "";
}

std::string ShadowOptions::Check() const {
  if (!Finite(alpha_min) || alpha_min <= 0 || alpha_min >= 1) return Field("shadow", "alpha_min", "must be in (0, 1)");
  if (!Finite(alpha_max) || alpha_max < 1 || alpha_max > 4) return Field("shadow", "alpha_max", "must be in [1, 4]");
  if (!Finite(hard_alpha_min) || hard_alpha_min <= 0 || hard_alpha_min >= 1)
    return Field("shadow", "hard_alpha_min", "must be in (0, 1)");
  if (!Finite(chroma_threshold) || chroma_threshold < 0 || chroma_threshold > 50)
    return Field("shadow", "chroma_threshold", "must be in [0, 50] sigmas");
  if (!Finite(chroma_fraction) || chroma_fraction < 0 || chroma_fraction > 0.5)
    return Field("shadow", "chroma_fraction", "must be in [0, 0.5]");
  if (edge_radius < 0 || edge_radius > 8) return Field("shadow", "edge_radius", "must be in [0, 8] pixels");
  if (!Finite(edge_alpha_drop) || edge_alpha_drop < 0 || edge_alpha_drop > 1)
    return Field("shadow", "edge_alpha_drop", "must be in [0, 1]");
  if (spill_radius < 0 || spill_radius > 8) return Field("shadow", "spill_radius", "must be in [0, 8] pixels");
  if (!Finite(floor_reach) || floor_reach < 0 || floor_reach > 100)
    return Field("shadow", "floor_reach", "must be in [0, 100] metres");
  return "";
}

std::string CleanupOptions::Check() const {
  if (!Finite(outline_min_mix) || outline_min_mix < 0 || outline_min_mix > 1)
    return Field("cleanup", "outline_min_mix", "must be in [0, 1]");
  if (open_radius < 0 || open_radius > 20) return Field("cleanup", "open_radius", "must be in [0, 20] pixels");
  if (close_radius < 0 || close_radius > 20) return Field("cleanup", "close_radius", "must be in [0, 20] pixels");
  if (!Finite(min_component_fraction) || min_component_fraction < 0 || min_component_fraction > 0.5)
    return Field("cleanup", "min_component_fraction", "must be in [0, 0.5]");
  if (!Finite(min_component_of_largest) || min_component_of_largest < 0 || min_component_of_largest > 1)
    return Field("cleanup", "min_component_of_largest", "must be in [0, 1]");
  if (!Finite(max_hole_fraction) || max_hole_fraction < 0 || max_hole_fraction > 0.5)
    return Field("cleanup", "max_hole_fraction", "must be in [0, 0.5]");
  if (trimap_radius < 0 || trimap_radius > 50) return Field("cleanup", "trimap_radius", "must be in [0, 50] pixels");
  return "";
}

std::string FrameCheckOptions::Check() const {
  if (!Finite(max_foreground_fraction) || max_foreground_fraction <= 0 || max_foreground_fraction > 1)
    return Field("checks", "max_foreground_fraction", "must be in (0, 1]");
  if (!Finite(min_foreground_fraction) || min_foreground_fraction < 0 ||
      min_foreground_fraction >= max_foreground_fraction)
    return Field("checks", "min_foreground_fraction", "must be in [0, checks.max_foreground_fraction)");
  if (!Finite(min_brightness_ratio) || min_brightness_ratio < 0 || min_brightness_ratio >= 1)
    return Field("checks", "min_brightness_ratio", "must be in [0, 1)");
  return "";
}

std::string KeyerOptions::Check() const {
  for (const std::string& e : {chroma.Check(), stat.Check(), shadow.Check(), cleanup.Check(), checks.Check()})
    if (!e.empty()) return e;
  return "";
}

namespace {
// One table of fields drives both directions, so ToJson and FromJson cannot disagree.
template <class Visitor>
void VisitFields(KeyerOptions& o, Visitor&& v) {
  v("chroma", "hue_centre_deg", o.chroma.hue_centre_deg);
  v("chroma", "hue_half_width_deg", o.chroma.hue_half_width_deg);
  v("chroma", "saturation_min", o.chroma.saturation_min);
  v("chroma", "value_min", o.chroma.value_min);
  v("stat", "min_clean_plates", o.stat.min_clean_plates);
  v("stat", "threshold", o.stat.threshold);
  v("stat", "sigma_floor", o.stat.sigma_floor);
  v("stat", "near_threshold", o.stat.near_threshold);
  v("stat", "sigma_pool_radius", o.stat.sigma_pool_radius);
  v("stat", "noise_gain", o.stat.noise_gain);
  v("shadow", "enabled", o.shadow.enabled);
  v("shadow", "alpha_min", o.shadow.alpha_min);
  v("shadow", "alpha_max", o.shadow.alpha_max);
  v("shadow", "hard_alpha_min", o.shadow.hard_alpha_min);
  v("shadow", "chroma_threshold", o.shadow.chroma_threshold);
  v("shadow", "chroma_fraction", o.shadow.chroma_fraction);
  v("shadow", "edge_radius", o.shadow.edge_radius);
  v("shadow", "edge_alpha_drop", o.shadow.edge_alpha_drop);
  v("shadow", "spill_radius", o.shadow.spill_radius);
  v("shadow", "floor_reach", o.shadow.floor_reach);
  v("cleanup", "outline_min_mix", o.cleanup.outline_min_mix);
  v("cleanup", "open_radius", o.cleanup.open_radius);
  v("cleanup", "close_radius", o.cleanup.close_radius);
  v("cleanup", "min_component_fraction", o.cleanup.min_component_fraction);
  v("cleanup", "min_component_of_largest", o.cleanup.min_component_of_largest);
  v("cleanup", "max_hole_fraction", o.cleanup.max_hole_fraction);
  v("cleanup", "trimap_radius", o.cleanup.trimap_radius);
  v("checks", "max_foreground_fraction", o.checks.max_foreground_fraction);
  v("checks", "min_foreground_fraction", o.checks.min_foreground_fraction);
  v("checks", "min_brightness_ratio", o.checks.min_brightness_ratio);
}
}  // namespace

std::string KeyerOptions::ToJson() const {
  ojson doc = ojson::object();
  KeyerOptions copy = *this;
  VisitFields(copy, [&](const char* group, const char* name, auto& value) { doc[group][name] = value; });
  return doc.dump(2);
}

KeyerOptions KeyerOptions::FromJson(const std::string& json_text, const std::string& source) {
  ojson doc;
  try {
    doc = ojson::parse(json_text);
  } catch (const ojson::exception& e) {
    throw InputError(source + " is not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object()) throw InputError(source + ": keyer options must be a JSON object");
  KeyerOptions o;
  VisitFields(o, [&](const char* group, const char* name, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (!doc.contains(group)) return;
    const ojson& g = doc[group];
    if (!g.is_object()) throw InputError(source + ": field '" + group + "' must be an object");
    if (!g.contains(name)) return;
    const ojson& f = g[name];
    const std::string where = source + ": field '" + group + "." + name + "'";
    if constexpr (std::is_same_v<T, bool>) {
      if (!f.is_boolean()) throw InputError(where + " must be true or false");
      value = f.get<bool>();
    } else if constexpr (std::is_same_v<T, int>) {
      if (!f.is_number_integer()) throw InputError(where + " must be an integer");
      value = f.get<int>();
    } else {
      if (!f.is_number()) throw InputError(where + " must be a number");
      value = f.get<double>();
    }
  });
  const std::string error = o.Check();
  if (!error.empty()) throw InputError(source + ": " + error);
  return o;
}

}  // namespace hullcap::keying
