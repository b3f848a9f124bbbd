// The scan picture: the virtual camera's frontal silhouette with the features found on it, the
// joint centres and bones of the skeleton, and the segmented surface (each front-facing surface
// point in its segment's colour), for the operator to check a template at a glance (paper, Fig. 4).
#pragma once

#include "skeleton/scan/template_builder.h"

#include <opencv2/core/mat.hpp>

#include <string>

namespace hullcap {

// BGR picture, `scale` screen pixels per silhouette pixel (1..8). What a failed build found is
// drawn too, with the reason written at the top.
cv::Mat DrawScanPicture(const TemplateBuildResult& result, int scale = 2);

// Writes DrawScanPicture as PNG, atomically. Throws InputError naming the file when it cannot.
void SaveScanPicture(const TemplateBuildResult& result, const std::string& path, int scale = 2);

}  // namespace hullcap
