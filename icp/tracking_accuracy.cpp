#include "icp/tracking_accuracy.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "skeleton/forward_kinematics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hullcap {

TruthJoints LoadTruthJoints(const std::string& path) {
  std::istringstream in(ReadFile(path));
  std::string line;
  if (!std::getline(in, line) || line.rfind("frame,joint,x,y,z", 0) != 0)
    throw InputError(path + ": the first line must be the header frame,joint,x,y,z.");
  TruthJoints out;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string f, name, x, y, z;
    if (!std::getline(ss, f, ',') || !std::getline(ss, name, ',') || !std::getline(ss, x, ',') ||
        !std::getline(ss, y, ',') || !std::getline(ss, z, ','))
      throw InputError(path + ": line " + std::to_string(number) + " does not have 5 fields.");
    try {
      out[std::stoi(f)][name] = Eigen::Vector3d(std::stod(x), std::stod(y), std::stod(z));
    } catch (const std::exception&) {
      throw InputError(path + ": line " + std::to_string(number) + " has a field that is not a number.");
    }
  }
  return out;
}

const std::vector<MeasuredSegment>& StandardMeasuredSegments() {
  static const std::vector<MeasuredSegment> k = {
      {"torso", "Hips", "Neck"},
      {"abdomen", "Spine", "Chest"},
      {"chest", "Chest", "Neck"},
      {"neck", "Neck", "Head"},
      {"head", "Head", "HeadTop"},
      {"left upper arm", "LeftArm", "LeftForeArm"},
      {"right upper arm", "RightArm", "RightForeArm"},
      {"left forearm", "LeftForeArm", "LeftHand"},
      {"right forearm", "RightForeArm", "RightHand"},
      {"left thigh", "LeftUpLeg", "LeftLeg"},
      {"right thigh", "RightUpLeg", "RightLeg"},
      {"left shin", "LeftLeg", "LeftFoot"},
      {"right shin", "RightLeg", "RightFoot"},
  };
  return k;
}

TrackingAccuracy CompareWithTruth(const KinematicModel& model, const std::vector<TrackedFrame>& frames,
                                  const TruthJoints& truth, bool include_poor) {
  TrackingAccuracy acc;
  const auto& segs = StandardMeasuredSegments();
  acc.segments.resize(segs.size());
  for (std::size_t s = 0; s < segs.size(); ++s) acc.segments[s].label = segs[s].label;
  acc.joints.resize(model.JointCount());
  for (int j = 0; j < model.JointCount(); ++j) acc.joints[j].name = model.name(j);
  std::vector<double> dir_sq(segs.size(), 0), dir_sum(segs.size(), 0), joint_sum(model.JointCount(), 0);
  double all_sum = 0;
  int all_count = 0;
  for (const TrackedFrame& t : frames) {
    if (t.fit.status == FitStatus::kFailed || (!include_poor && t.fit.status == FitStatus::kPoor)) continue;
    if (int(t.fit.world_from_joint.size()) != model.JointCount()) continue;
    const auto it = truth.find(t.frame);
    if (it == truth.end()) continue;
    const auto& tj = it->second;
    ++acc.frames;
    auto estimated = [&](const std::string& name, const std::string& from, Eigen::Vector3d* p) {
      const int j = model.Find(name);
      if (j >= 0) {
        *p = t.fit.world_from_joint[j].translation();
        return true;
      }
      const int f = model.Find(from);
      if (f < 0) return false;
      *p = BoneEndWorld(model, t.fit.world_from_joint, f);
      return true;
    };
    for (std::size_t s = 0; s < segs.size(); ++s) {
      const auto a = tj.find(segs[s].from), b = tj.find(segs[s].to);
      Eigen::Vector3d ea, eb;
      if (a == tj.end() || b == tj.end() || !estimated(segs[s].from, segs[s].from, &ea) ||
          !estimated(segs[s].to, segs[s].from, &eb))
        continue;
      const Eigen::Vector3d td = (b->second - a->second).normalized(), ed = (eb - ea).normalized();
      const double deg = std::acos(std::clamp(td.dot(ed), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
      SegmentAccuracy& sa = acc.segments[s];
      ++sa.frames;
      dir_sq[s] += deg * deg;
      dir_sum[s] += deg;
      sa.direction_max_deg = std::max(sa.direction_max_deg, deg);
    }
    for (int j = 0; j < model.JointCount(); ++j) {
      const auto p = tj.find(model.name(j));
      if (p == tj.end()) continue;
      const double cm = 100 * (t.fit.world_from_joint[j].translation() - p->second).norm();
      JointAccuracy& ja = acc.joints[j];
      ++ja.frames;
      joint_sum[j] += cm;
      ja.max_cm = std::max(ja.max_cm, cm);
      all_sum += cm;
      ++all_count;
    }
  }
  for (std::size_t s = 0; s < segs.size(); ++s) {
    SegmentAccuracy& sa = acc.segments[s];
    if (sa.frames) {
      sa.direction_rmse_deg = std::sqrt(dir_sq[s] / sa.frames);
      sa.direction_mean_deg = dir_sum[s] / sa.frames;
    }
  }
  for (int j = 0; j < model.JointCount(); ++j)
    if (acc.joints[j].frames) acc.joints[j].mean_cm = joint_sum[j] / acc.joints[j].frames;
  acc.joint_centre_mean_cm = all_count ? all_sum / all_count : 0.0;
  return acc;
}

std::string TrackingAccuracy::Table() const {
  std::ostringstream s;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d frames compared with the ground truth\n", frames);
  s << buf;
  s << "segment            direction RMSE  mean   max (deg)\n";
  for (const SegmentAccuracy& a : segments) {
    if (!a.frames) continue;
    std::snprintf(buf, sizeof buf, "%-18s %8.2f %8.2f %6.2f\n", a.label.c_str(), a.direction_rmse_deg,
                  a.direction_mean_deg, a.direction_max_deg);
    s << buf;
  }
  s << "joint centre       mean   max (cm)\n";
  for (const JointAccuracy& j : joints) {
    if (!j.frames) continue;
    std::snprintf(buf, sizeof buf, "%-18s %6.2f %6.2f\n", j.name.c_str(), j.mean_cm, j.max_cm);
    s << buf;
  }
  std::snprintf(buf, sizeof buf, "all joint centres: mean %.2f cm", joint_centre_mean_cm);
  s << buf;
  return s.str();
}

}  // namespace hullcap
