// The visual hull of one frameset: a pure function of the rig, the silhouettes and the options.
#pragma once

#include "carve/carve_options.h"
#include "carve/carve_result.h"
#include "rigs/rig.h"

#include <opencv2/core/mat.hpp>

#include <vector>

namespace hullcap {

// silhouettes: one per rig camera, in rig order; CV_8UC1 of the camera's size, non-zero =
// foreground. An empty Mat marks a camera without a usable silhouette this frame: it is unknown
// (carves nothing) and the result carries a warning naming it.
// Throws InputError for bad options, a wrong number of silhouettes, or a silhouette of the wrong
// type or size (naming the camera). Expected bad outcomes (empty hull, hull on the volume's
// boundary, too few silhouettes) are a status with a reason.
CarveResult CarveFrameset(const Rig& rig, const std::vector<cv::Mat>& silhouettes, const CarveOptions& options);

}  // namespace hullcap
