#include "common/atomic_file.h"

#include "common/disk_full_error.h"
#include "common/input_error.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hullcap {

void WriteFileAtomically(const std::string& path, const void* data, std::size_t size, bool fsync_file) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ThrowWriteError("create", tmp, errno);
  const char* p = static_cast<const char*>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      ThrowWriteError("write", path, err);
    }
    p += w;
    left -= std::size_t(w);
  }
  if (fsync_file && ::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    ThrowWriteError("write", path, err);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    ThrowWriteError("write", path, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    ThrowWriteError("move '" + tmp + "' to", path, err);
  }
}

void WriteFileAtomically(const std::string& path, const std::string& text, bool fsync_file) {
  WriteFileAtomically(path, text.data(), text.size(), fsync_file);
}

namespace {
// The writer's pid of "<name>.tmp-<pid>" or "<name>.tmp-<pid>.<ext>" (common/atomic_file.h's temporary
// name, and that of writers that pick the format by extension, such as the mesh writer); 0 if none.
long TemporaryPid(const std::string& name) {
  const std::size_t p = name.rfind(".tmp-");
  if (p == std::string::npos || p + 5 >= name.size()) return 0;
  std::size_t i = p + 5;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9') ++i;
  if (i == p + 5 || i - p - 5 > 9) return 0;
  const long pid = std::stol(name.substr(p + 5, i - p - 5));
  if (i == name.size()) return pid;
  if (name[i] != '.' || i + 1 == name.size()) return 0;
  for (std::size_t k = i + 1; k < name.size(); ++k)
    if (!std::isalnum(static_cast<unsigned char>(name[k]))) return 0;
  return pid;
}

bool Running(long pid) { return pid > 0 && (::kill(pid_t(pid), 0) == 0 || errno == EPERM); }
}  // namespace

void RemoveLeftoverTemporaries(const std::string& dir) {
  std::error_code ec;
  const long self = ::getpid();
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = TemporaryPid(it->path().filename().string());
    if (pid != 0 && (pid == self || !Running(pid))) {
      std::error_code rm;
      std::filesystem::remove(it->path(), rm);
    }
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError("cannot read '" + path + "'");
  return ss.str();
}

}  // namespace hullcap
