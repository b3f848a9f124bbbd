// The only file of the carve module that includes PCL.
#include "carve/surface_cloud_io.h"

#include "rigs/input_error.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <filesystem>
#include <system_error>
#include <unistd.h>

namespace hullcap {

namespace {
std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}
}  // namespace

void SaveSurfaceCloud(const SurfaceCloud& cloud, const std::string& path) {
  const std::string ext = Extension(path);
  if (ext != ".ply" && ext != ".pcd") throw InputError("surface file '" + path + "': use a .ply or .pcd name");
  pcl::PointCloud<pcl::PointNormal> pc;
  pc.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointNormal& p = pc[i];
    p.x = cloud.points[i].x();
    p.y = cloud.points[i].y();
    p.z = cloud.points[i].z();
    p.normal_x = cloud.normals[i].x();
    p.normal_y = cloud.normals[i].y();
    p.normal_z = cloud.normals[i].z();
    p.curvature = 0;
  }
  pc.width = std::uint32_t(cloud.size());
  pc.height = 1;
  pc.is_dense = true;
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = target.parent_path() /
                                    ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()));
  int rc = -1;
  try {
    rc = ext == ".ply" ? pcl::io::savePLYFileBinary(tmp.string(), pc) : pcl::io::savePCDFileBinary(tmp.string(), pc);
  } catch (const std::exception&) {
    rc = -1;
  }
  std::error_code ec;
  if (rc != 0) {
    std::filesystem::remove(tmp, ec);
    throw InputError("could not write surface file '" + path + "' (disk full or folder not writable?)");
  }
  std::filesystem::rename(tmp, target, ec);
  if (ec) throw InputError("could not write surface file '" + path + "': " + ec.message());
}

SurfaceCloud LoadSurfaceCloud(const std::string& path) {
  const std::string ext = Extension(path);
  if (!std::filesystem::exists(path)) throw InputError("surface file '" + path + "' does not exist");
  pcl::PointCloud<pcl::PointNormal> pc;
  int rc = -1;
  try {
    // PCL warns about the camera element its own PLY writer adds; only real errors matter here.
    pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
    rc = ext == ".ply" ? pcl::io::loadPLYFile(path, pc) : pcl::io::loadPCDFile(path, pc);
  } catch (const std::exception&) {
    rc = -1;
  }
  if (rc != 0) throw InputError("could not read surface file '" + path + "'");
  SurfaceCloud cloud;
  cloud.points.reserve(pc.size());
  cloud.normals.reserve(pc.size());
  for (const pcl::PointNormal& p : pc) {
    cloud.points.emplace_back(p.x, p.y, p.z);
    cloud.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  }
  return cloud;
}

}  // namespace hullcap
