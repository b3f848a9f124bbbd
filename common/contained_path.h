// Paths named inside the studio's files (a session's rig file, a recording's camera files, camera
// names that become folder names) stay inside the folder of the file that names them: a damaged or
// hostile file cannot make hullcap read or write elsewhere ("../../etc", "/home/x"). Paths a user
// gives on the command line are theirs and are not checked here.
#pragma once

#include <string>

namespace hullcap {

// A name usable as one file or folder name on every system the studio runs on: not empty, at most
// 255 bytes, not "." or "..", no '/', '\\', ':' or control characters. Camera names are such names.
bool IsSafeFileName(const std::string& name);

// `folder`/`relative` when `relative` is relative and, taken lexically, stays inside `folder`
// ("cameras/cam00.raw", "./rig.json"; "sub/../rig.json" too). Otherwise throws InputError naming
// `where` (the file and field that named the path), the path and why.
std::string ContainedPath(const std::string& folder, const std::string& relative, const std::string& where);

}  // namespace hullcap
