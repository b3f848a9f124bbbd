#include "studio_app/export/bvh_writer.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace hullcap::exporting {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// World (Z up) to BVH (Y up): a proper rotation.
Eigen::Matrix3d BvhFromWorld() {
  Eigen::Matrix3d C;
  C << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return C;
}

Eigen::Vector3d ToBvhCm(const Eigen::Vector3d& v) { return 100.0 * (BvhFromWorld() * v); }

void WriteVec(std::ostringstream& out, const Eigen::Vector3d& v) {
  out << v.x() << " " << v.y() << " " << v.z();
}

void WriteJoint(const AnimationClip& clip, const std::vector<std::vector<int>>& children, int j, int depth,
                std::ostringstream& out) {
  const std::string ind(2 * depth, ' ');
  const ClipJoint& joint = clip.joints[j];
  const Eigen::Vector3d offset =
      joint.parent < 0 ? Eigen::Vector3d::Zero() : ToBvhCm(joint.rest_position - clip.joints[joint.parent].rest_position);
  out << ind << (joint.parent < 0 ? "ROOT " : "JOINT ") << joint.name << "\n" << ind << "{\n";
  out << ind << "  OFFSET ";
  WriteVec(out, offset);
  out << "\n";
  if (joint.parent < 0)
    out << ind << "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  else
    out << ind << "  CHANNELS 3 Zrotation Xrotation Yrotation\n";
  if (children[j].empty()) {
    out << ind << "  End Site\n" << ind << "  {\n" << ind << "    OFFSET ";
    WriteVec(out, ToBvhCm(joint.rest_end - joint.rest_position));
    out << "\n" << ind << "  }\n";
  }
  for (int c : children[j]) WriteJoint(clip, children, c, depth + 1, out);
  out << ind << "}\n";
}

}  // namespace

Eigen::Vector3d EulerZXYDegrees(const Eigen::Matrix3d& R) {
  // R = Rz(a) Rx(b) Ry(c): R(2,1) = sin b; R(0,1) = -sin a cos b; R(1,1) = cos a cos b;
  // R(2,0) = -cos b sin c; R(2,2) = cos b cos c.
  const double sb = std::max(-1.0, std::min(1.0, R(2, 1)));
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-10) {
    a = std::atan2(-R(0, 1), R(1, 1));
    c = std::atan2(-R(2, 0), R(2, 2));
  } else {  // gimbal lock: put everything into a
    a = std::atan2(R(1, 0), R(0, 0));
    c = 0.0;
  }
  return {a * kRadToDeg, b * kRadToDeg, c * kRadToDeg};
}

std::string BvhText(const AnimationClip& clip, const BvhOptions& options) {
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write BVH: " + err);
  std::vector<std::vector<int>> children(clip.joints.size());
  for (std::size_t j = 1; j < clip.joints.size(); ++j) children[clip.joints[j].parent].push_back(int(j));
  std::ostringstream out;
  out << std::fixed << std::setprecision(options.decimals);
  out << "HIERARCHY\n";
  WriteJoint(clip, children, 0, 0, out);
  out << "MOTION\nFrames: " << clip.frames.size() << "\n";
  out << "Frame Time: " << std::setprecision(8) << 1.0 / clip.fps << "\n" << std::setprecision(options.decimals);
  // Channel order in the MOTION lines follows the depth-first order of the hierarchy.
  std::vector<int> order;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    order.push_back(j);
    for (auto it = children[j].rbegin(); it != children[j].rend(); ++it) stack.push_back(*it);
  }
  const Eigen::Matrix3d C = BvhFromWorld();
  const ClipFrame* last_valid = nullptr;
  for (const ClipFrame& f0 : clip.frames) {
    const ClipFrame* f = &f0;
    if (!f0.valid && options.hold_invalid_frames && last_valid) f = last_valid;
    if (f0.valid) last_valid = &f0;
    bool first = true;
    for (int j : order) {
      const Eigen::Matrix3d W = C * f->world_rotation[j].toRotationMatrix() * C.transpose();
      Eigen::Matrix3d Q = W;
      if (clip.joints[j].parent >= 0) {
        const Eigen::Matrix3d Wp = C * f->world_rotation[clip.joints[j].parent].toRotationMatrix() * C.transpose();
        Q = Wp.transpose() * W;
      }
      if (clip.joints[j].parent < 0) {
        WriteVec(out, ToBvhCm(f->root_position));
        out << " ";
      }
      const Eigen::Vector3d e = EulerZXYDegrees(Q);
      if (!first && clip.joints[j].parent >= 0) out << " ";
      WriteVec(out, e);
      first = false;
    }
    out << "\n";
  }
  return out.str();
}

void WriteBvh(const AnimationClip& clip, const std::string& path, const BvhOptions& options) {
  WriteFileAtomically(path, BvhText(clip, options));
}

}  // namespace hullcap::exporting
