// GigE Vision cameras for tests: Aravis's fake network cameras (arv-fake-gv-camera-0.8), one process
// per camera at 127.0.0.(11 + i) with serial HCNET-0<i>, run inside a private network namespace
// (namespace_runner.h) so that only that namespace's loopback addresses are ever used.
#pragma once

#include "capture/devices.h"
#include "namespace_runner.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace hullcap::capture::testing {

inline const char* FakeGigeTool() { return "arv-fake-gv-camera-0.8"; }
inline std::string FakeGigeSerial(int i) { return "HCNET-0" + std::to_string(i); }
inline std::string FakeGigeAddress(int i) { return "127.0.0." + std::to_string(11 + i); }

// Inside the namespace: loopback up, one address per camera. Returns false when a command failed.
inline bool SetUpFakeGigeLoopback(int n) {
  if (Shell("ip link set lo up") != 0) return false;
  for (int i = 0; i < n; ++i)
    if (Shell("ip addr add " + FakeGigeAddress(i) + "/8 dev lo") != 0) return false;
  return true;
}

// Why fake GigE cameras cannot run here ("" when they can): no namespaces, or the tool is missing.
inline std::string FakeGigeUnavailableReason() {
  const std::string why = NamespaceUnavailableReason("n");
  if (!why.empty()) return why;
  if (Shell(std::string("command -v ") + FakeGigeTool() + " >/dev/null 2>&1") != 0)
    return std::string(FakeGigeTool()) + " (package aravis-tools) is not installed";
  return "";
}

// The camera processes, stopped (by their pids) when this ends.
class FakeNetworkCameras {
 public:
  // lost_per_thousand > 0: each camera drops that share of its stream packets (the tool's -r).
  explicit FakeNetworkCameras(int n, int lost_per_thousand = 0) {
    for (int i = 0; i < n; ++i) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the test
        const std::string a = FakeGigeAddress(i), s = FakeGigeSerial(i), r = std::to_string(lost_per_thousand);
        if (lost_per_thousand > 0)
          ::execlp(FakeGigeTool(), FakeGigeTool(), "-i", a.c_str(), "-s", s.c_str(), "-r", r.c_str(), (char*)nullptr);
        else
          ::execlp(FakeGigeTool(), FakeGigeTool(), "-i", a.c_str(), "-s", s.c_str(), (char*)nullptr);
        ::_exit(127);
      }
      pids_.push_back(pid);
    }
  }
  ~FakeNetworkCameras() {
    for (pid_t p : pids_) ::kill(p, SIGTERM);
    for (pid_t p : pids_) ::kill(p, SIGCONT);  // a stopped camera must see its SIGTERM
    for (pid_t p : pids_) ::waitpid(p, nullptr, 0);
  }
  FakeNetworkCameras(const FakeNetworkCameras&) = delete;
  FakeNetworkCameras& operator=(const FakeNetworkCameras&) = delete;

  // Sends `sig` to camera i's process (SIGKILL: it vanishes; SIGSTOP/SIGCONT: it freezes, resumes).
  void Signal(int i, int sig) const { ::kill(pids_[std::size_t(i)], sig); }
  // Waits until all answer discovery; returns how many did.
  int WaitForDiscovery(double seconds) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int found = 0;
    while (std::chrono::steady_clock::now() < end) {
      std::set<std::string> serials;
      for (const DeviceInfo& d : DiscoverDevices()) serials.insert(d.serial);
      found = 0;
      for (int i = 0; i < int(pids_.size()); ++i) found += serials.count(FakeGigeSerial(i)) > 0;
      if (found == int(pids_.size())) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return found;
  }

 private:
  std::vector<pid_t> pids_;
};

}  // namespace hullcap::capture::testing
