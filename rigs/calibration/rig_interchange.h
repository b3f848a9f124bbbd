// Calibrations from other tools, converted to and from hullcap rigs (docs/formats.md, "Calibration imports"):
//   - OpenCV FileStorage YAML in EasyMocap's layout: intri.yml (names, K_<cam>, dist_<cam>, optional
//     H_<cam>, W_<cam>) and extri.yml (names, R_<cam> Rodrigues vector, Rot_<cam>, T_<cam>), metres;
//   - the CMU Panoptic Studio calibration JSON (calibration_<seq>.json: cameras with name, type,
//     resolution, panel, node, K, distCoef, R, t), translations in centimetres;
//   - the Pose2Sim / Anipose TOML layout ([cam_N] name, size = [w, h], matrix, distortions, rotation as a
//     Rodrigues vector, translation, fisheye), metres for Pose2Sim (Anipose: the board's unit).
// All three store world-to-camera transforms (x_cam = R·X + t) and OpenCV distortion, as hullcap does;
// only the unit of t and the world's up axis may differ, which the options convert.
#pragma once

#include "rigs/rig.h"

#include <optional>
#include <string>
#include <vector>

namespace hullcap {

enum class RigFormat { kEasyMocap, kPanoptic, kToml };
const char* ToString(RigFormat format);                                      // "easymocap", "panoptic", "toml"
RigFormat ParseRigFormat(const std::string& text, const std::string& source);  // throws InputError

struct RigImportOptions {
  std::string name = "imported";  // rig name
  std::string units;              // unit of the file's translations: "m", "cm" or "mm"; empty = the format's
                                  // own (EasyMocap m, Panoptic cm, TOML m)
  std::string up_axis = "+z";     // the file's world axis that points up ("+x" .. "-z"); turned into +Z
  std::optional<CaptureVolume> capture_volume;  // default: a 2 x 2 x 2.2 m box where the optical axes meet
  int width = 0, height = 0;      // image size when the file has none (EasyMocap without H_/W_)
  std::string panoptic_type;      // Panoptic: keep only cameras of this type ("hd", "vga", "kinect-color"); empty = all
  std::string Check() const;
};

struct RigImport {
  Rig rig;
  std::vector<std::string> warnings;  // guesses the import had to make (e.g. image size from the principal point)
};

// Each validates the result (ValidateRig) and throws InputError naming the file, camera and field.
RigImport ImportEasyMocap(const std::string& intri_yml, const std::string& extri_yml, const RigImportOptions& options);
RigImport ImportPanoptic(const std::string& json_path, const RigImportOptions& options);
RigImport ImportCalibrationToml(const std::string& toml_path, const RigImportOptions& options);

// Writers. EasyMocap: <dir>/intri.yml and <dir>/extri.yml (metres); Panoptic: one JSON file (cm); TOML
// (metres). Atomic writes; throw InputError on I/O failure.
void ExportEasyMocap(const Rig& rig, const std::string& dir);
void ExportPanoptic(const Rig& rig, const std::string& json_path);
void ExportCalibrationToml(const Rig& rig, const std::string& toml_path);

// Shared by the importers: unit scale and up-axis rotation applied, capture volume set, rig validated.
RigImport FinishImportedRig(Rig rig, const RigImportOptions& options, const std::string& default_units,
                            const std::string& source, std::vector<std::string> warnings);

// Rodrigues vector <-> rotation matrix (OpenCV's convention).
Eigen::Matrix3d RotationFromRodrigues(const Eigen::Vector3d& r);
Eigen::Vector3d RodriguesFromRotation(const Eigen::Matrix3d& R);

}  // namespace hullcap
