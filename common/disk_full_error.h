// A write refused because the disk (or the user's quota) is full. It is an InputError, so every
// command stops with exit code 2 and its sentence; stages that flag a failed frame and go on stop at
// this one instead: every later frame would fail the same way, and what was finished is kept.
#pragma once

#include "common/input_error.h"

#include <string>

namespace hullcap {

class DiskFullError : public InputError {
 public:
  explicit DiskFullError(const std::string& message) : InputError(message) {}
};

// True for the errno values of a full disk or quota (ENOSPC, EDQUOT).
bool IsDiskFullErrno(int err);

// Throws DiskFullError when `err` says the disk is full, else InputError: "cannot <what> '<path>': <reason>".
[[noreturn]] void ThrowWriteError(const std::string& what, const std::string& path, int err);

// For writers that only say "failed" (PCL, OpenMesh): true when the file system holding `path` (its
// folder) has less than 1 MiB left, so the failure is put down to the full disk.
bool DiskLooksFull(const std::string& path);

}  // namespace hullcap
