// The only file of the carve module that includes PCL.
#include "carve/surface_cloud_io.h"

#include "carve/point_file_header.h"
#include "common/atomic_file.h"
#include "common/disk_full_error.h"
#include "common/input_error.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/conversions.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>

#include <algorithm>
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
    if (DiskLooksFull(path)) throw DiskFullError("could not write surface file '" + path + "': the disk is full");
    throw InputError("could not write surface file '" + path + "' (is the folder writable?)");
  }
  std::filesystem::rename(tmp, target, ec);
  if (ec) throw InputError("could not write surface file '" + path + "': " + ec.message());
}

SurfaceCloud LoadSurfaceCloud(const std::string& path) {
  const std::string ext = Extension(path);
  if (!std::filesystem::exists(path)) throw InputError("surface file '" + path + "' does not exist");
  // PCL trusts the header (a damaged one crashes it or sizes its buffers): checked first.
  if (ext == ".ply" || ext == ".pcd") {
    const std::string bytes = ReadFile(path);
    const std::string problem = ext == ".ply" ? PlyHeaderProblem(bytes) : PcdHeaderProblem(bytes);
    if (!problem.empty()) throw InputError("surface file '" + path + "': " + problem);
  }
  pcl::PointCloud<pcl::PointNormal> pc;
  int rc = -1;
  try {
    // PCL warns about the camera element its own PLY writer adds; only real errors matter here.
    pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
    // Read as a blob first: a PLY's camera element sets its width and height, which the conversion
    // to points trusts, so they must agree with the data read.
    pcl::PCLPointCloud2 blob;
    rc = ext == ".ply" ? pcl::io::loadPLYFile(path, blob) : pcl::io::loadPCDFile(path, blob);
    if (rc == 0 && std::uint64_t(blob.width) * blob.height * blob.point_step != blob.data.size())
      throw InputError("surface file '" + path + "': its size (" + std::to_string(blob.width) + " x " +
                       std::to_string(blob.height) + " points) does not match its data (damaged camera element?)");
    // The conversion indexes the data by row_step and each field's offset: both must lie inside it.
    if (rc == 0 && blob.width > 0 && blob.height > 0) {
      if (blob.point_step == 0 || std::uint64_t(blob.row_step) != std::uint64_t(blob.width) * blob.point_step)
        throw InputError("surface file '" + path + "': its point layout (" + std::to_string(blob.point_step) +
                         " bytes per point, " + std::to_string(blob.row_step) + " per row) is inconsistent");
      for (const pcl::PCLPointField& f : blob.fields)
        if (std::uint64_t(f.offset) + std::uint64_t(std::max<std::uint32_t>(f.count, 1)) * pcl::getFieldSize(f.datatype) >
            blob.point_step)
          throw InputError("surface file '" + path + "': field '" + f.name + "' lies outside its point (" +
                           std::to_string(blob.point_step) + " bytes)");
    }
    if (rc == 0 && std::uint64_t(blob.width) * blob.height > 0) pcl::fromPCLPointCloud2(blob, pc);
  } catch (const InputError&) {
    throw;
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
