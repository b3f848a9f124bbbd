#include "common/path_within.h"

#include <system_error>

namespace hullcap {

namespace fs = std::filesystem;

bool PathWithin(const fs::path& path, const fs::path& tree) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec);
  if (ec) return false;
  const fs::path t = fs::weakly_canonical(tree, ec);
  if (ec || t.empty()) return false;
  auto pi = p.begin();
  for (auto ti = t.begin(); ti != t.end(); ++ti, ++pi) {
    if (ti->empty()) continue;  // a trailing separator
    if (pi == p.end() || *pi != *ti) return false;
  }
  return true;
}

}  // namespace hullcap
