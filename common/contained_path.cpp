#include "common/contained_path.h"

#include "common/input_error.h"

#include <filesystem>

namespace hullcap {

namespace fs = std::filesystem;

bool IsSafeFileName(const std::string& name) {
  if (name.empty() || name.size() > 255 || name == "." || name == "..") return false;
  for (const char ch : name) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f || c == '/' || c == '\\' || c == ':') return false;
  }
  return true;
}

std::string ContainedPath(const std::string& folder, const std::string& relative, const std::string& where) {
  auto refuse = [&](const std::string& why) {
    throw InputError(where + ": the path '" + relative + "' " + why +
                     "; a path named inside a file must stay inside the file's folder.");
  };
  if (relative.empty()) refuse("is empty");
  if (relative.find('\0') != std::string::npos) refuse("holds a NUL character");
  const fs::path p(relative);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) refuse("is absolute");
  const fs::path normal = p.lexically_normal();
  if (normal.empty() || normal == ".") refuse("names the folder itself");
  if (*normal.begin() == "..") refuse("leads out of the folder");
  return (fs::path(folder) / normal).string();
}

}  // namespace hullcap
