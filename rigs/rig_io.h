// Reading and writing rig files (format "hullcap-rig/1", docs/formats.md).
#pragma once

#include "rigs/rig.h"

#include <string>
#include <vector>

namespace hullcap {

// Loads and validates a rig file. Throws InputError naming the file, the camera and the field for:
// unreadable or malformed JSON, a missing or mistyped field, a wrong format tag, R not a rotation,
// a non-positive focal length or image size, a principal point outside the image, an empty or
// inverted capture volume, a camera that sees none of the capture volume, duplicate names or serials.
// Rotations that are rotations but for the rounding of a printed file are made exactly orthonormal
// first (OrthonormaliseRotations); `notes`, when given, receives a sentence per corrected camera.
Rig LoadRig(const std::string& path, std::vector<std::string>* notes = nullptr);
// The same from JSON text; `source` names the origin in error messages.
Rig ParseRig(const std::string& json_text, const std::string& source, std::vector<std::string>* notes = nullptr);

// Validates an in-memory rig with the same rules as LoadRig; throws InputError.
void ValidateRig(const Rig& rig, const std::string& source);

// Replaces each camera's R that is within `tolerance` of a rotation (max |R R^T - I| entry, det > 0:
// a calibration printed to a few decimals) by the nearest rotation (SVD), and returns a sentence
// per camera corrected, naming it and the size of the correction (R within 1e-9 of a rotation is left
// as it is). R farther from a rotation than the tolerance is left
// for ValidateRig to refuse.
std::vector<std::string> OrthonormaliseRotations(Rig* rig, const std::string& source, double tolerance = 1e-3);

// Writes the rig (atomically: a temporary file renamed into place). Throws InputError on I/O failure.
void SaveRig(const Rig& rig, const std::string& path);
std::string RigToJson(const Rig& rig);

}  // namespace hullcap
