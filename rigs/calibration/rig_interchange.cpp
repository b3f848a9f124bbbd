#include "rigs/calibration/rig_interchange.h"

#include "common/input_error.h"
#include "rigs/rig_io.h"

#include <Eigen/Dense>

#include <cmath>

namespace hullcap {

const char* ToString(RigFormat f) {
  switch (f) {
    case RigFormat::kEasyMocap: return "easymocap";
    case RigFormat::kPanoptic: return "panoptic";
    case RigFormat::kToml: return "toml";
  }
  return "easymocap";
}

RigFormat ParseRigFormat(const std::string& text, const std::string& source) {
  if (text == "easymocap" || text == "opencv" || text == "yml" || text == "yaml") return RigFormat::kEasyMocap;
  if (text == "panoptic" || text == "cmu") return RigFormat::kPanoptic;
  if (text == "toml" || text == "pose2sim" || text == "anipose") return RigFormat::kToml;
  throw InputError(source + ": format '" + text + "' is unknown; expected easymocap, panoptic or toml");
}

namespace {
double UnitScale(const std::string& units, const std::string& source) {
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  throw InputError(source + ": units '" + units + "' are unknown; expected m, cm or mm");
}

// Rotation taking the given axis to +Z (a proper rotation).
Eigen::Matrix3d UpRotation(const std::string& up, const std::string& source) {
  Eigen::Matrix3d Q;
  if (up == "+z") Q.setIdentity();
  else if (up == "-z") Q << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  else if (up == "+y") Q << 1, 0, 0, 0, 0, -1, 0, 1, 0;    // y -> z, z -> -y
  else if (up == "-y") Q << 1, 0, 0, 0, 0, 1, 0, -1, 0;    // -y -> z, z -> y
  else if (up == "+x") Q << 0, 0, -1, 0, 1, 0, 1, 0, 0;    // x -> z, z -> -x
  else if (up == "-x") Q << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  else throw InputError(source + ": up axis '" + up + "' is unknown; expected +x, -x, +y, -y, +z or -z");
  return Q;
}
}  // namespace

std::string RigImportOptions::Check() const {
  if (!units.empty() && units != "m" && units != "cm" && units != "mm") return "units must be m, cm or mm";
  static const char* kAxes[] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  bool axis_ok = false;
  for (const char* a : kAxes) axis_ok = axis_ok || up_axis == a;
  if (!axis_ok) return "up_axis must be one of +x, -x, +y, -y, +z, -z";
  if (width < 0 || height < 0) return "width/height must not be negative";
  if (capture_volume && !((capture_volume->max.array() > capture_volume->min.array()).all()))
    return "capture_volume: max must exceed min on every axis";
  return {};
}

Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& r) {
  const double a = r.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, r / a).toRotationMatrix();
}

Eigen::Vector3d RodriguesFromRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

RigImport FinishImportedRig(Rig rig, const RigImportOptions& o, const std::string& default_units,
                            const std::string& source, std::vector<std::string> warnings) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError(source + ": import options: " + err);
  if (rig.cameras.empty()) throw InputError(source + ": the file lists no cameras");
  const double scale = UnitScale(o.units.empty() ? default_units : o.units, source);
  const Eigen::Matrix3d Q = UpRotation(o.up_axis, source);  // X_new = Q X_old
  for (Camera& cam : rig.cameras) {
    cam.cam_from_world_R = cam.cam_from_world_R * Q.transpose();
    cam.cam_from_world_t *= scale;
  }
  rig.name = o.name;
  if (o.capture_volume) {
    rig.capture_volume = *o.capture_volume;
  } else {
    // Least-squares point nearest to every optical axis: sum (I - d d^T)(p - C) = 0.
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (const Camera& cam : rig.cameras) {
      const Eigen::Vector3d d = cam.cam_from_world_R.row(2).transpose();
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
      A += P;
      b += P * cam.Centre();
    }
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    if (rig.cameras.size() >= 2 && std::abs(A.determinant()) > 1e-9) centre = A.ldlt().solve(b);
    else centre = rig.cameras[0].Centre() + 3.0 * rig.cameras[0].cam_from_world_R.row(2).transpose();
    rig.capture_volume.min = Eigen::Vector3d(centre.x() - 1.0, centre.y() - 1.0, centre.z() - 1.1);
    rig.capture_volume.max = Eigen::Vector3d(centre.x() + 1.0, centre.y() + 1.0, centre.z() + 1.1);
    warnings.push_back("capture volume not given: a 2 x 2 x 2.2 m box around the point the optical axes meet, centre (" +
                       std::to_string(centre.x()) + ", " + std::to_string(centre.y()) + ", " +
                       std::to_string(centre.z()) + ") m");
  }
  for (std::string& note : OrthonormaliseRotations(&rig, source)) warnings.push_back(std::move(note));
  ValidateRig(rig, source);
  return {rig, warnings};
}

}  // namespace hullcap
