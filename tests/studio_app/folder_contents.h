// What a command left in a folder, comparable between runs: for the tests that check a resumed or
// chained run writes the same files as an uninterrupted one.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace hullcap::testing {

// Relative path -> content of every file below a folder.
using FolderContents = std::map<std::string, std::string>;

// JSON files are parsed and written again without the fields `drop` names (at any depth); the
// folder's own path inside a file reads "SESSION".
FolderContents ReadFolderContents(const std::filesystem::path& dir,
                                  const std::function<bool(const std::string&)>& drop);

// "created", "seconds" and "*_ms": the fields two runs of the same inputs differ in by time alone.
bool IsTimingField(const std::string& key);

// One sentence per difference (empty when equal), saying how `got` differs from `expected`.
std::vector<std::string> Differences(const FolderContents& expected, const FolderContents& got);

}  // namespace hullcap::testing
