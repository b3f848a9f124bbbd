#include "studio_app/stage_registry.h"

#include "common/input_error.h"

#include <algorithm>
#include <map>

namespace hullcap::app {

StageOptions::StageOptions(CLI::App* cmd, std::string stage, bool batch, std::set<std::string> shared_names)
    : cmd_(cmd), stage_(std::move(stage)), batch_(batch), shared_(std::move(shared_names)) {}

std::string StageOptions::Names(const std::string& name) const {
  if (!batch_) return name;
  const std::string prefixed = "--" + stage_ + "-" + name.substr(2);
  return shared_.count(name) ? prefixed : prefixed + "," + name;
}

CLI::Option* StageOptions::Flag(const std::string& name, bool& value, const std::string& help) {
  names_.insert(name);
  return cmd_->add_flag(Names(name), value, help);
}

std::vector<StageRegistration>& StageRegistry() {
  static std::vector<StageRegistration> registry;
  return registry;
}

std::string StageNames() {
  std::vector<std::string> names;
  for (const StageRegistration& r : StageRegistry()) names.push_back(r.name);
  std::sort(names.begin(), names.end());
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

const StageRegistration& FindStage(const std::string& name) {
  for (const StageRegistration& r : StageRegistry())
    if (r.name == name) return r;
  throw InputError("unknown stage '" + name + "' (the stages are: " + StageNames() + ")");
}

std::set<std::string> SharedOptionNames(const std::set<std::string>& reserved) {
  std::map<std::string, int> uses;
  for (const std::string& n : reserved) ++uses[n];
  for (const StageRegistration& r : StageRegistry()) {
    CLI::App scratch;
    StageOptions o(&scratch, r.name, false);
    r.make()->AddOptions(o);
    for (const std::string& n : o.names()) ++uses[n];
  }
  std::set<std::string> shared;
  for (const auto& [name, count] : uses)
    if (count > 1) shared.insert(name);
  return shared;
}

}  // namespace hullcap::app
