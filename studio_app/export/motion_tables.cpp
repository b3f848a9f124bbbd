#include "studio_app/export/motion_tables.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <iomanip>
#include <map>
#include <sstream>

namespace hullcap::exporting {

void WriteJointCentresCsv(const AnimationClip& clip, const std::string& path) {
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write '" + path + "': " + err);
  std::ostringstream out;
  out << std::fixed << std::setprecision(5) << "frame,joint,x,y,z\n";
  for (const ClipFrame& f : clip.frames) {
    const auto p = clip.JointPositions(f);
    for (std::size_t j = 0; j < clip.joints.size(); ++j)
      out << f.frame << "," << clip.joints[j].name << "," << p[j].x() << "," << p[j].y() << "," << p[j].z() << "\n";
  }
  WriteFileAtomically(path, out.str());
}

void WriteJointAnglesCsv(const std::vector<JointAngles>& angles, const std::string& path) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << "frame,joint,axes,angle1_deg,angle2_deg,angle3_deg,qw,qx,qy,qz\n";
  for (const JointAngles& a : angles) {
    out << a.frame << "," << a.joint << "," << a.axes;
    for (int k = 0; k < 3; ++k) {
      out << ",";
      if (k < int(a.degrees.size())) out << a.degrees[k];
    }
    out << std::setprecision(6) << "," << a.rotation.w() << "," << a.rotation.x() << "," << a.rotation.y() << ","
        << a.rotation.z() << std::setprecision(4) << "\n";
  }
  WriteFileAtomically(path, out.str());
}

void WriteFrameFitCsv(const std::vector<FrameFit>& fits, const std::string& path) {
  std::ostringstream out;
  out << "frame,ok,reason,residual_m,inlier_ratio\n";
  for (const FrameFit& f : fits) {
    std::string reason = f.reason;
    for (char& c : reason)
      if (c == ',' || c == '\n') c = ';';
    out << f.frame << "," << (f.ok ? 1 : 0) << "," << reason << "," << std::setprecision(6) << f.residual_m << ","
        << f.inlier_ratio << "\n";
  }
  WriteFileAtomically(path, out.str());
}

void WriteMotionJson(const AnimationClip& clip, const std::vector<JointAngles>& angles,
                     const std::vector<FrameFit>& fits, const std::string& path) {
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write '" + path + "': " + err);
  nlohmann::ordered_json doc;
  doc["format"] = "hullcap-motion/1";
  doc["fps"] = clip.fps;
  doc["units"] = {{"position", "metres, world frame, Z up"}, {"angles", "degrees, each joint's axis order"}};
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const ClipJoint& j : clip.joints)
    joints.push_back({{"name", j.name}, {"parent", j.parent < 0 ? "" : clip.joints[j.parent].name}});
  doc["joints"] = joints;
  std::map<int, std::vector<const JointAngles*>> by_frame;
  for (const JointAngles& a : angles) by_frame[a.frame].push_back(&a);
  std::map<int, const FrameFit*> fit_by_frame;
  for (const FrameFit& f : fits) fit_by_frame[f.frame] = &f;
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (const ClipFrame& f : clip.frames) {
    nlohmann::ordered_json jf;
    jf["frame"] = f.frame;
    if (auto it = fit_by_frame.find(f.frame); it != fit_by_frame.end()) {
      jf["ok"] = it->second->ok;
      jf["reason"] = it->second->reason;
      jf["residual_m"] = it->second->residual_m;
      jf["inlier_ratio"] = it->second->inlier_ratio;
    } else {
      jf["ok"] = f.valid;
      jf["reason"] = f.status;
    }
    const auto p = clip.JointPositions(f);
    nlohmann::ordered_json centres = nlohmann::ordered_json::object();
    for (std::size_t j = 0; j < clip.joints.size(); ++j) centres[clip.joints[j].name] = {p[j].x(), p[j].y(), p[j].z()};
    jf["joint_centres"] = centres;
    nlohmann::ordered_json ang = nlohmann::ordered_json::object();
    for (const JointAngles* a : by_frame[f.frame])
      ang[a->joint] = {{"axes", a->axes},
                       {"degrees", a->degrees},
                       {"quaternion_wxyz", {a->rotation.w(), a->rotation.x(), a->rotation.y(), a->rotation.z()}}};
    jf["joint_angles"] = ang;
    frames.push_back(jf);
  }
  doc["frames"] = frames;
  WriteFileAtomically(path, doc.dump(1) + "\n");
}

}  // namespace hullcap::exporting
