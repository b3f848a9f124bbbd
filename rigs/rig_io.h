// Reading and writing rig files (format "hullcap-rig/1", docs/formats.md).
#pragma once

#include "rigs/rig.h"

#include <string>

namespace hullcap {

// Loads and validates a rig file. Throws InputError naming the file, the camera and the field for:
// unreadable or malformed JSON, a missing or mistyped field, a wrong format tag, R not a rotation,
// a non-positive focal length or image size, a principal point outside the image, an empty or
// inverted capture volume, a camera that sees none of the capture volume, duplicate names or serials.
Rig LoadRig(const std::string& path);
// The same from JSON text; `source` names the origin in error messages.
Rig ParseRig(const std::string& json_text, const std::string& source);

// Validates an in-memory rig with the same rules as LoadRig; throws InputError.
void ValidateRig(const Rig& rig, const std::string& source);

// Writes the rig (atomically: a temporary file renamed into place). Throws InputError on I/O failure.
void SaveRig(const Rig& rig, const std::string& path);
std::string RigToJson(const Rig& rig);

}  // namespace hullcap
