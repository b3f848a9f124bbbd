#include "studio_app/export/opensim_writer.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

namespace hullcap::exporting {
namespace {

void CheckOrThrow(const OpenSimOptions& o, const AnimationClip& clip, const std::string& what) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError(what + " options: " + err);
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write " + what + ": " + err);
}

}  // namespace

Eigen::Vector3d OpenSimFromWorld(const Eigen::Vector3d& w) { return {w.x(), w.z(), -w.y()}; }

std::string OpenSimOptions::Check() const {
  if (decimals < 1 || decimals > 12) return "decimals must be between 1 and 12";
  return {};
}

std::string TrcText(const AnimationClip& clip, const MarkerSet& markers, const std::string& file_name,
                    const OpenSimOptions& options) {
  CheckOrThrow(options, clip, "TRC");
  if (const std::string err = markers.Check(clip); !err.empty()) throw InputError("cannot write TRC: " + err);
  const int n = int(clip.frames.size());
  const int m = int(markers.markers.size());
  std::ostringstream out;
  out << std::fixed << std::setprecision(2);
  out << "PathFileType\t4\t(X/Y/Z)\t" << file_name << "\n";
  out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  out << clip.fps << "\t" << clip.fps << "\t" << n << "\t" << m << "\tm\t" << clip.fps << "\t1\t" << n << "\n";
  out << "Frame#\tTime";
  for (const VirtualMarker& v : markers.markers) out << "\t" << v.name << "\t\t";
  out << "\n\t";
  for (int i = 1; i <= m; ++i) out << "\tX" << i << "\tY" << i << "\tZ" << i;
  out << "\n\n";
  out << std::setprecision(options.decimals);
  for (int k = 0; k < n; ++k) {
    const ClipFrame& f = clip.frames[std::size_t(k)];
    out << (k + 1) << "\t" << std::setprecision(6) << k / clip.fps << std::setprecision(options.decimals);
    if (f.valid) {
      for (const Eigen::Vector3d& p : MarkerPositions(clip, markers, f)) {
        const Eigen::Vector3d o = OpenSimFromWorld(p);
        out << "\t" << o.x() << "\t" << o.y() << "\t" << o.z();
      }
    } else {
      for (int i = 0; i < m; ++i) out << "\t\t\t";
    }
    out << "\n";
  }
  return out.str();
}

void WriteTrc(const AnimationClip& clip, const MarkerSet& markers, const std::string& path,
              const OpenSimOptions& options) {
  std::string text;
  try {
    text = TrcText(clip, markers, std::filesystem::path(path).filename().string(), options);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  WriteFileAtomically(path, text);
}

std::string MotColumnName(const std::string& joint, char axis) {
  static const std::map<std::string, std::pair<std::string, std::string>> kBase = {
      {"Hips", {"pelvis", ""}},      {"Spine", {"lumbar", ""}},       {"Chest", {"thorax", ""}},
      {"Neck", {"neck", ""}},        {"Head", {"head", ""}},          {"LeftArm", {"shoulder", "_l"}},
      {"LeftForeArm", {"elbow", "_l"}}, {"LeftHand", {"wrist", "_l"}}, {"RightArm", {"shoulder", "_r"}},
      {"RightForeArm", {"elbow", "_r"}}, {"RightHand", {"wrist", "_r"}}, {"LeftUpLeg", {"hip", "_l"}},
      {"LeftLeg", {"knee", "_l"}},   {"LeftFoot", {"ankle", "_l"}},   {"RightUpLeg", {"hip", "_r"}},
      {"RightLeg", {"knee", "_r"}},  {"RightFoot", {"ankle", "_r"}}};
  const char* what = axis == 'Y' ? "flex" : axis == 'X' ? "side" : "twist";
  const auto it = kBase.find(joint);
  if (it != kBase.end()) return it->second.first + "_" + what + it->second.second;
  std::string lower;
  for (char c : joint) lower.push_back(std::isalnum(static_cast<unsigned char>(c)) ? char(std::tolower(c)) : '_');
  return lower + "_" + what;
}

std::string MotText(const AnimationClip& clip, const std::vector<JointAngles>& angles, const std::string& name,
                    const OpenSimOptions& options) {
  CheckOrThrow(options, clip, "MOT");
  // Columns: every (joint, axis) in clip joint order, axes as the angles report them.
  std::map<std::string, std::string> axes_of;
  for (const JointAngles& a : angles)
    if (!axes_of.count(a.joint)) axes_of[a.joint] = a.axes;
  std::vector<std::pair<std::string, int>> columns;  // joint, axis index
  std::vector<std::string> header = {"time", "pelvis_tx", "pelvis_ty", "pelvis_tz"};
  for (const ClipJoint& j : clip.joints) {
    const auto it = axes_of.find(j.name);
    if (it == axes_of.end()) continue;
    for (std::size_t k = 0; k < it->second.size(); ++k) {
      columns.push_back({j.name, int(k)});
      header.push_back(MotColumnName(j.name, it->second[k]));
    }
  }
  std::map<int, std::map<std::string, const JointAngles*>> by_frame;
  for (const JointAngles& a : angles) by_frame[a.frame][a.joint] = &a;
  std::ostringstream out;
  out << name << "\nversion=1\nnRows=" << clip.frames.size() << "\nnColumns=" << header.size()
      << "\ninDegrees=yes\n\n"
      << "Units are S.I. units (second, meters, Newtons, ...)\n"
      << "Angles are in degrees. Axes: OpenSim ground, Y up (hullcap world (x, y, z) -> (x, z, -y)).\n"
      << "\nendheader\n";
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "\t" : "") << header[i];
  out << "\n" << std::fixed;
  for (std::size_t k = 0; k < clip.frames.size(); ++k) {
    const ClipFrame& f = clip.frames[k];
    out << std::setprecision(6) << double(k) / clip.fps << std::setprecision(options.decimals);
    const auto row = by_frame.find(f.frame);
    if (!f.valid || row == by_frame.end()) {
      for (std::size_t i = 1; i < header.size(); ++i) out << "\tNaN";
      out << "\n";
      continue;
    }
    const Eigen::Vector3d root = OpenSimFromWorld(f.root_position);
    out << "\t" << root.x() << "\t" << root.y() << "\t" << root.z();
    for (const auto& [joint, k_axis] : columns) {
      const auto a = row->second.find(joint);
      if (a == row->second.end() || k_axis >= int(a->second->degrees.size()))
        out << "\tNaN";
      else
        out << "\t" << a->second->degrees[std::size_t(k_axis)];
    }
    out << "\n";
  }
  return out.str();
}

void WriteMot(const AnimationClip& clip, const std::vector<JointAngles>& angles, const std::string& path,
              const OpenSimOptions& options) {
  std::string text;
  try {
    text = MotText(clip, angles, std::filesystem::path(path).filename().string(), options);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  WriteFileAtomically(path, text);
}

}  // namespace hullcap::exporting
