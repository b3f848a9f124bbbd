#include "studio_app/export/joint_names.h"

#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <set>

namespace hullcap::exporting {

namespace profiles {
const char* EmbeddedText(const char* name);  // generated from profiles/*.json (CMakeLists.txt)
}

const std::vector<std::string>& JointNameProfileNames() {
  static const std::vector<std::string> names = {"hullcap", "mixamo", "humanik", "unreal"};
  return names;
}

JointNameProfile ParseJointNameProfile(const std::string& json_text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": not valid JSON (" + e.what() + ").");
  }
  if (!j.is_object() || j.value("format", "") != "hullcap-joint-names/1")
    throw InputError(source + ": 'format' must be \"hullcap-joint-names/1\".");
  JointNameProfile p;
  p.name = j.value("name", "");
  if (p.name.empty()) throw InputError(source + ": 'name' is missing.");
  p.description = j.value("description", "");
  if (!j.contains("joints") || !j["joints"].is_object()) throw InputError(source + ": 'joints' must be an object.");
  std::set<std::string> used;
  for (auto it = j["joints"].begin(); it != j["joints"].end(); ++it) {
    if (!it.value().is_string() || it.value().get<std::string>().empty())
      throw InputError(source + ": joints." + it.key() + " must be a non-empty name.");
    const std::string to = it.value().get<std::string>();
    if (!used.insert(to).second) throw InputError(source + ": the name '" + to + "' is given to two joints.");
    p.joints[it.key()] = to;
  }
  return p;
}

JointNameProfile LoadJointNameProfile(const std::string& name) {
  const char* text = profiles::EmbeddedText(name.c_str());
  if (!text) {
    std::string list;
    for (const std::string& n : JointNameProfileNames()) list += (list.empty() ? "" : ", ") + n;
    throw InputError("joint-name profile '" + name + "' is not one of " + list + ".");
  }
  return ParseJointNameProfile(text, "joint-name profile " + name);
}

AnimationClip RenameJoints(const AnimationClip& clip, const JointNameProfile& profile) {
  AnimationClip out = clip;
  std::string missing;
  for (ClipJoint& j : out.joints) {
    auto it = profile.joints.find(j.name);
    if (it == profile.joints.end())
      missing += (missing.empty() ? "" : ", ") + j.name;
    else
      j.name = it->second;
  }
  if (!missing.empty()) throw InputError("joint-name profile " + profile.name + " does not name the joints " + missing + ".");
  return out;
}

}  // namespace hullcap::exporting
