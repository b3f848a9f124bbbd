#include "common/disk_full_error.h"

#include <sys/statvfs.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace hullcap {

bool IsDiskFullErrno(int err) { return err == ENOSPC || err == EDQUOT; }

void ThrowWriteError(const std::string& what, const std::string& path, int err) {
  const std::string sentence = "cannot " + what + " '" + path + "': " + std::strerror(err);
  if (IsDiskFullErrno(err)) throw DiskFullError(sentence);
  throw InputError(sentence);
}

bool DiskLooksFull(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return false;
  return std::uintmax_t(st.f_bavail) * st.f_frsize < (std::uintmax_t(1) << 20);
}

}  // namespace hullcap
