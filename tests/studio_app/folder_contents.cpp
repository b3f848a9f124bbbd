#include "folder_contents.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace hullcap::testing {
namespace fs = std::filesystem;

namespace {
void Drop(nlohmann::json& j, const std::function<bool(const std::string&)>& drop) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (drop(it.key())) {
        it = j.erase(it);
      } else {
        Drop(*it, drop);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) Drop(e, drop);
  }
}
}  // namespace

FolderContents ReadFolderContents(const fs::path& dir, const std::function<bool(const std::string&)>& drop) {
  FolderContents out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string content = ss.str();
    if (e.path().extension() == ".json") {
      nlohmann::json j = nlohmann::json::parse(content, nullptr, false);
      if (!j.is_discarded()) {
        Drop(j, drop);
        content = j.dump(1);
      }
    }
    for (std::size_t at; (at = content.find(dir.string())) != std::string::npos;)
      content.replace(at, dir.string().size(), "SESSION");
    out[fs::relative(e.path(), dir).string()] = std::move(content);
  }
  return out;
}

bool IsTimingField(const std::string& key) {
  return key == "created" || key == "seconds" || (key.size() > 3 && key.compare(key.size() - 3, 3, "_ms") == 0);
}

std::vector<std::string> Differences(const FolderContents& expected, const FolderContents& got) {
  std::vector<std::string> out;
  for (const auto& [path, content] : expected) {
    const auto it = got.find(path);
    if (it == got.end()) out.push_back(path + " is missing");
    else if (it->second != content) out.push_back(path + " differs");
  }
  for (const auto& [path, content] : got)
    if (!expected.count(path)) out.push_back(path + " is extra");
  return out;
}

}  // namespace hullcap::testing
