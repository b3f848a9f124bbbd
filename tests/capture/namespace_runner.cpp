#include "namespace_runner.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace hullcap::capture::testing {

bool InTestNamespace() {
  const char* v = std::getenv("HULLCAP_TEST_IN_NAMESPACE");
  return v && std::string(v) == "1";
}

int Shell(const std::string& command) {
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

std::string NamespaceUnavailableReason(const std::string& flags) {
  if (Shell("command -v unshare >/dev/null 2>&1") != 0) return "the unshare tool (util-linux) is not installed";
  if (Shell("unshare -r" + flags + " true >/dev/null 2>&1") != 0)
    return "unprivileged namespaces (unshare -r" + flags + ") are not permitted here";
  return "";
}

int RunCurrentTestInNamespace(const std::string& flags, std::string* output) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string filter = std::string(info->test_suite_name()) + "." + info->name();
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return 127;
  exe[n] = '\0';
  const std::string cmd = "HULLCAP_TEST_IN_NAMESPACE=1 unshare -r" + flags + " -- '" + std::string(exe) +
                          "' --gtest_filter='" + filter + "' 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return 127;
  std::array<char, 4096> buf;
  std::string out;
  while (std::fgets(buf.data(), int(buf.size()), p)) {
    out += buf.data();
    std::fputs(buf.data(), stdout);  // the child's report is part of this test's output
  }
  const int rc = ::pclose(p);
  if (output) *output = out;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace hullcap::capture::testing
