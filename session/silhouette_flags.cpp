#include "session/silhouette_flags.h"
#include "session/silhouette_set.h"

namespace hullcap {
namespace {
const char* const kFlagNameTable[] = {"missing", "wrong_size", "empty", "all_foreground", "dark", "", "", "",
                                      "chroma_only", "touches_border"};
constexpr int kFlagNameCount = int(sizeof(kFlagNameTable) / sizeof(kFlagNameTable[0]));
}  // namespace

std::vector<std::string> FlagNames(std::uint32_t flags) {
  std::vector<std::string> out;
  for (int i = 0; i < kFlagNameCount; ++i)
    if ((flags >> i) & 1u && kFlagNameTable[i][0]) out.push_back(kFlagNameTable[i]);
  return out;
}

std::uint32_t ParseFlagName(const std::string& name) {
  for (int i = 0; i < kFlagNameCount; ++i)
    if (kFlagNameTable[i][0] && name == kFlagNameTable[i]) return 1u << i;
  return 0;
}

std::string KeyerFlagReason(std::uint32_t flags, const std::string& warning) {
  std::string why;
  for (const std::string& name : FlagNames(flags & kUnusableFlags)) why += (why.empty() ? "" : ", ") + name;
  if (why.empty()) return why;
  if (!warning.empty()) why += " (" + warning + ")";
  return "flagged by the keyer: " + why;
}

}  // namespace hullcap
