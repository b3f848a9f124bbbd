// Runs the current test again inside fresh Linux namespaces (`unshare -r<flags>`), e.g. a network
// namespace with only a loopback device, or a mount namespace with a small tmpfs. The child is
// this test binary with --gtest_filter set to the current test and HULLCAP_TEST_IN_NAMESPACE=1.
#pragma once

#include <string>

namespace hullcap::capture::testing {

// True inside the re-executed child.
bool InTestNamespace();
// Empty when `unshare -r<flags> true` works here, else why not.
std::string NamespaceUnavailableReason(const std::string& flags);
// Re-runs the current test inside `unshare -r<flags>` and returns its exit status (0 = passed).
int RunCurrentTestInNamespace(const std::string& flags, std::string* output = nullptr);
// Runs a shell command, returns its exit status.
int Shell(const std::string& command);

}  // namespace hullcap::capture::testing
