// Crash-safe file writing: the data goes to "<path>.tmp-<pid>", is flushed, then renamed over
// <path>, so a reader never sees a half-written file and a crash leaves the old file intact.
#pragma once

#include <cstddef>
#include <string>

namespace hullcap {

// Throws InputError naming the path and the system's reason (for example "No space left on device").
void WriteFileAtomically(const std::string& path, const void* data, std::size_t size, bool fsync_file = false);
void WriteFileAtomically(const std::string& path, const std::string& text, bool fsync_file = false);
// Removes the temporaries ("<name>.tmp-<pid>", "<name>.tmp-<pid>.<ext>") that a write left in `dir`
// when its process was killed: those of processes no longer running, and this process' own. Called
// once a stage's outputs are complete. Errors are ignored (a leftover is harmless, only untidy).
void RemoveLeftoverTemporaries(const std::string& dir);
// Reads a whole file; throws InputError naming the path when it cannot.
std::string ReadFile(const std::string& path);

}  // namespace hullcap
