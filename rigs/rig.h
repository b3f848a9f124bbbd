// The studio rig: its cameras and the capture volume. An immutable model: built or loaded once,
// never changed while a session is processed.
#pragma once

#include "rigs/camera.h"

#include <optional>
#include <string>
#include <vector>

namespace hullcap {

// Axis-aligned box in world coordinates (metres) where the performer stands.
struct CaptureVolume {
  Eigen::Vector3d min = Eigen::Vector3d(-1.0, -1.0, 0.0);
  Eigen::Vector3d max = Eigen::Vector3d(1.0, 1.0, 2.2);
  Eigen::Vector3d Centre() const { return 0.5 * (min + max); }
  Eigen::Vector3d Size() const { return max - min; }
  bool Contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  // The 8 corners, index bit 0 = x, bit 1 = y, bit 2 = z (0 = min, 1 = max).
  Eigen::Vector3d Corner(int i) const {
    return {(i & 1) ? max.x() : min.x(), (i & 2) ? max.y() : min.y(), (i & 4) ? max.z() : min.z()};
  }
};

struct Rig {
  std::string name;
  CaptureVolume capture_volume;
  std::vector<Camera> cameras;

  int CameraCount() const { return int(cameras.size()); }
  // Index of the camera with that name or serial, or -1.
  int FindCamera(const std::string& name) const;
  int FindSerial(const std::string& serial) const;
};

// How much of the capture volume a camera sees: the fraction of a regular grid of sample points
// in the volume (including its corners) that project inside the image, in front of the camera.
double VisibleVolumeFraction(const Camera& camera, const CaptureVolume& volume, int samples_per_axis = 9);

}  // namespace hullcap
