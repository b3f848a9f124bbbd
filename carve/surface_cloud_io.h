// Writing and reading surface clouds (points with normals) as PLY or PCD through PCL's pcl::io,
// converting to pcl::PointNormal only inside surface_cloud_io.cpp.
#pragma once

#include "carve/carve_result.h"

#include <string>

namespace hullcap {

// ".ply" or ".pcd" (both binary). Written atomically; throws InputError naming the file on failure.
void SaveSurfaceCloud(const SurfaceCloud& cloud, const std::string& path);
SurfaceCloud LoadSurfaceCloud(const std::string& path);

}  // namespace hullcap
