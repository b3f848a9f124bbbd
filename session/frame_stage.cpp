#include "session/frame_stage.h"

#include <filesystem>

namespace hullcap {

const char* ToString(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kFlagged: return "flagged";
    case FrameStatus::kFailed: return "failed";
    case FrameStatus::kMissing: return "missing";
  }
  return "?";
}

std::string OutputPath(const std::string& base_dir, const std::string& path) {
  std::string base = base_dir;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  if (!base.empty() && path.size() > base.size() && path.compare(0, base.size(), base) == 0 && path[base.size()] == '/')
    return path.substr(base.size() + 1);
  return std::filesystem::absolute(path).string();
}

FrameInputs& FrameInputs::Value(const std::string& name, const std::string& value) {
  items.push_back({false, name, value});
  return *this;
}
FrameInputs& FrameInputs::Value(const std::string& name, long long value) { return Value(name, std::to_string(value)); }
FrameInputs& FrameInputs::File(const std::string& path) {
  items.push_back({true, "", path});
  return *this;
}

}  // namespace hullcap
