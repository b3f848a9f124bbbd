#include "common/free_space.h"

#include "common/input_error.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace hullcap {

namespace fs = std::filesystem;

FreeSpace FreeSpaceAt(const std::string& path) {
  FreeSpace out;
  if (const char* fake = std::getenv("HULLCAP_FREE_SPACE_BYTES")) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(fake, &end, 10);
    if (end != fake && *end == '\0') {
      out.known = true;
      out.available = v;
      return out;
    }
  }
  std::error_code ec;
  fs::path p = fs::absolute(path.empty() ? fs::path(".") : fs::path(path), ec);
  if (ec) return out;
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p == p.parent_path()) return out;
    p = p.parent_path();
  }
  const fs::space_info s = fs::space(p, ec);
  if (ec || s.available == static_cast<std::uintmax_t>(-1)) return out;
  out.known = true;
  out.available = s.available;
  return out;
}

std::string FormatBytes(std::uintmax_t bytes) {
  char buf[64];
  const double b = double(bytes);
  if (b >= 1e9) std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  else if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
  else if (b >= 1e3) std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f bytes", b);
  return buf;
}

void RequireFreeSpace(const std::string& path, std::uintmax_t need_bytes, const std::string& what) {
  constexpr std::uintmax_t kMargin = std::uintmax_t(64) << 20;
  const FreeSpace free = FreeSpaceAt(path);
  if (!free.known || free.available >= need_bytes + kMargin) return;
  throw InputError("not enough free disk space for " + what + " in " + path + ": at least " +
                   FormatBytes(need_bytes + kMargin) + " is needed and " + FormatBytes(free.available) +
                   " is free; free some space or write the output elsewhere.");
}

}  // namespace hullcap
