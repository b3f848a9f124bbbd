#include "studio_app/report/headless_display.h"

#include "common/input_error.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace hullcap::report {
namespace {

pid_t g_xvfb = 0;

void StopXvfb() {
  if (g_xvfb > 0) {
    ::kill(g_xvfb, SIGTERM);
    ::waitpid(g_xvfb, nullptr, 0);
    g_xvfb = 0;
  }
}

bool LockFileExists(int n) {
  struct stat st;
  const std::string lock = "/tmp/.X" + std::to_string(n) + "-lock";
  return ::stat(lock.c_str(), &st) == 0;
}

}  // namespace

std::string EnsureDisplay() {
  static std::mutex mutex;
  static std::string display;
  std::lock_guard<std::mutex> lock(mutex);
  if (!display.empty()) return display;
  if (const char* d = std::getenv("DISPLAY"); d && *d) return display = d;
  for (int n = 90 + int(::getpid() % 100); n < 400; ++n) {
    if (LockFileExists(n)) continue;
    const std::string name = ":" + std::to_string(n);
    // Unflushed output would be written twice: once by the child when it reopens stdout.
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = ::fork();
    if (pid < 0) break;
    if (pid == 0) {
      // Child: silence Xvfb and exec it.
      std::freopen("/dev/null", "w", stdout);
      std::freopen("/dev/null", "w", stderr);
      ::execlp("Xvfb", "Xvfb", name.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp", (char*)nullptr);
      ::_exit(127);
    }
    // Wait for the server's socket to appear (or the child to die).
    const std::string socket = "/tmp/.X11-unix/X" + std::to_string(n);
    for (int i = 0; i < 100; ++i) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
          throw InputError("no X display is set and Xvfb could not be started: install the 'xvfb' package "
                           "(scripts/install-deps.sh does) or set DISPLAY");
        break;  // display taken by someone else; try the next number
      }
      struct stat st;
      if (::stat(socket.c_str(), &st) == 0) {
        g_xvfb = pid;
        std::atexit(StopXvfb);
        ::setenv("DISPLAY", name.c_str(), 1);
        return display = name;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
  }
  throw InputError("no X display is set and no private Xvfb display could be started");
}

}  // namespace hullcap::report
