#include "rigs/rig.h"

namespace hullcap {

int Rig::FindCamera(const std::string& camera_name) const {
  for (int i = 0; i < CameraCount(); ++i)
    if (cameras[i].name == camera_name) return i;
  return -1;
}

int Rig::FindSerial(const std::string& serial) const {
  for (int i = 0; i < CameraCount(); ++i)
    if (cameras[i].serial == serial) return i;
  return -1;
}

double VisibleVolumeFraction(const Camera& camera, const CaptureVolume& volume, int samples_per_axis) {
  const int n = std::max(2, samples_per_axis);
  int seen = 0, total = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d f(double(i) / (n - 1), double(j) / (n - 1), double(k) / (n - 1));
        const Eigen::Vector3d p = volume.min + f.cwiseProduct(volume.Size());
        Eigen::Vector2d uv;
        ++total;
        if (camera.Project(p, &uv) && camera.InImage(uv)) ++seen;
      }
  return double(seen) / total;
}

}  // namespace hullcap
