// One camera's keyer model as bytes, for processes that did not build it: a distributed run builds
// each camera's model once, in one rank, and sends it to the others (docs/distributed.md) instead of
// every rank reading the clean plates and auto-tuning. The bytes hold what the model is built from —
// the clean-plate statistics (mean and sigma per pixel, as float32), their warnings, the tuned settings
// and the tuning figures — and decoding calls KeyerModel::Build with exactly those, so the decoded
// model keys every frame bit for bit as the original. The encoding is not versioned: only processes
// of the same hullcap build exchange it.
#pragma once

#include "capture/keying/clean_plate_stats.h"
#include "capture/keying/key_session.h"

#include <string>

namespace hullcap::keying {

// `stats`: the statistics `build.model` was built from (BuildCameraModel's stats_out).
std::string EncodeCameraModel(int camera, const CameraModelBuild& build, const CleanPlateStats& stats);

// Rebuilds the model for rig camera `camera` of `session`. Throws InputError naming `source` when the
// bytes do not decode or belong to another camera or image size.
CameraModelBuild DecodeCameraModel(const Session& session, int camera, const std::string& bytes,
                                   const std::string& source);

}  // namespace hullcap::keying
