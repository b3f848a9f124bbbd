#include "icp/tracking_io.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/json_integer.h"
#include "session/session_layout.h"
#include "skeleton/forward_kinematics.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace hullcap {

namespace {

using nlohmann::json;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double Round(double v, double step) { return std::round(v / step) * step; }
json Vec(const Eigen::Vector3d& v, double step) { return json::array({Round(v.x(), step), Round(v.y(), step), Round(v.z(), step)}); }
json Quat(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one sign, w >= 0
  return json::array({Round(q.w(), 1e-9), Round(q.x(), 1e-9), Round(q.y(), 1e-9), Round(q.z(), 1e-9)});
}

FitStatus ParseStatus(const std::string& s, const std::string& source) {
  if (s == "ok") return FitStatus::kOk;
  if (s == "poor") return FitStatus::kPoor;
  if (s == "failed") return FitStatus::kFailed;
  throw InputError(source + ": field 'status' is '" + s + "', expected ok, poor or failed.");
}

FitStatus ParseFitStatus(const std::string& text, const std::string& source) {
  for (FitStatus s : {FitStatus::kOk, FitStatus::kPoor, FitStatus::kFailed})
    if (text == ToString(s)) return s;
  throw InputError(source + ": unknown fit status '" + text + "'");
}
}  // namespace

std::string TrackedFrameToJson(const KinematicModel& model, const TrackedFrame& t) {
  const FrameFit& f = t.fit;
  json j;
  j["format"] = "hullcap-pose/1";
  j["frame"] = t.frame;
  j["status"] = ToString(f.status);
  j["reason"] = f.reason;
  j["hull"] = t.hull;
  j["inlier_ratio"] = Round(f.inlier_ratio, 1e-6);
  j["data_explained"] = Round(f.data_explained, 1e-6);
  j["residual_mm"] = Round(1000 * f.residual_rms, 1e-4);
  j["hypotheses"] = f.hypotheses;
  j["recovered"] = f.recovered;
  j["from_start_pose"] = f.from_start_pose;
  j["dof_clamped_angles"] = f.dof.clamped_angles;
  const bool have_pose = int(f.pose.angles.size()) == model.JointCount();
  const bool have_world = int(f.world_from_joint.size()) == model.JointCount();
  if (have_pose) {
    j["root_position"] = Vec(f.pose.root_position, 1e-6);
    if (have_world) j["root_orientation"] = Quat(Eigen::Quaterniond(f.world_from_joint[0].linear()));
    json joints = json::array();
    for (int i = 0; i < model.JointCount(); ++i) {
      json ji;
      ji["name"] = model.name(i);
      ji["axes"] = model.axes(i);
      json a = json::array();
      for (int k = 0; k < model.DofCount(i); ++k) a.push_back(Round(f.pose.angles[i][k] / kDeg, 1e-6));
      ji["angles_deg"] = a;
      ji["quaternion"] = Quat(MotionQuaternion(model, f.pose, i));
      if (have_world) {
        ji["position"] = Vec(f.world_from_joint[i].translation(), 1e-6);
        ji["world_quaternion"] = Quat(Eigen::Quaterniond(f.world_from_joint[i].linear()));
      }
      if (i < int(f.segments.size())) ji["inlier_ratio"] = Round(f.segments[i].inlier_ratio, 1e-6);
      joints.push_back(ji);
    }
    j["joints"] = joints;
  }
  return j.dump(1) + "\n";
}

void SaveTrackedFrame(const KinematicModel& model, const TrackedFrame& frame, const std::string& path) {
  WriteFileAtomically(path, TrackedFrameToJson(model, frame));
}

TrackedFrame ParseTrackedFrame(const KinematicModel& model, const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(source + ": not valid JSON (" + std::string(e.what()) + ").");
  }
  auto need = [&](const json& o, const char* key) -> const json& {
    if (!o.is_object() || !o.contains(key)) throw InputError(source + ": field '" + key + "' is missing.");
    return o.at(key);
  };
  auto number = [&](const json& v, const std::string& field) {
    if (!v.is_number()) throw InputError(source + ": field '" + field + "' must be a number.");
    return v.get<double>();
  };
  if (!need(j, "format").is_string() || j["format"] != "hullcap-pose/1")
    throw InputError(source + ": field 'format' must be 'hullcap-pose/1'.");
  TrackedFrame t;
  t.frame = int(number(need(j, "frame"), "frame"));
  if (!need(j, "status").is_string()) throw InputError(source + ": field 'status' must be a string.");
  t.fit.status = ParseStatus(j["status"].get<std::string>(), source);
  if (j.contains("reason") && j["reason"].is_string()) t.fit.reason = j["reason"].get<std::string>();
  if (j.contains("hull") && j["hull"].is_string()) t.hull = j["hull"].get<std::string>();
  if (j.contains("inlier_ratio")) t.fit.inlier_ratio = number(j["inlier_ratio"], "inlier_ratio");
  if (j.contains("data_explained")) t.fit.data_explained = number(j["data_explained"], "data_explained");
  if (j.contains("residual_mm")) t.fit.residual_rms = number(j["residual_mm"], "residual_mm") / 1000;
  if (j.contains("hypotheses")) t.fit.hypotheses = int(number(j["hypotheses"], "hypotheses"));
  if (j.contains("recovered") && j["recovered"].is_boolean()) t.fit.recovered = j["recovered"].get<bool>();
  if (j.contains("from_start_pose") && j["from_start_pose"].is_boolean())
    t.fit.from_start_pose = j["from_start_pose"].get<bool>();
  t.fit.segments.resize(model.JointCount());
  if (!j.contains("joints")) {
    // A frame without a pose (no hull): the neutral pose stands in, flagged by its status.
    t.fit.pose = NeutralPose(model);
    t.fit.world_from_joint = ForwardKinematics(model, t.fit.pose);
    return t;
  }
  const json& joints = j["joints"];
  if (!joints.is_array() || int(joints.size()) != model.JointCount())
    throw InputError(source + ": field 'joints' must list the template's " + std::to_string(model.JointCount()) +
                     " joints.");
  BodyPose pose = NeutralPose(model);
  const json& rp = need(j, "root_position");
  if (!rp.is_array() || rp.size() != 3) throw InputError(source + ": field 'root_position' must be 3 numbers.");
  pose.root_position = Eigen::Vector3d(number(rp[0], "root_position"), number(rp[1], "root_position"),
                                       number(rp[2], "root_position"));
  for (int i = 0; i < model.JointCount(); ++i) {
    const json& ji = joints[i];
    const std::string at = "joints[" + std::to_string(i) + "]";
    if (!need(ji, "name").is_string() || ji["name"].get<std::string>() != model.name(i))
      throw InputError(source + ": " + at + " is not joint '" + model.name(i) + "' of the template.");
    if (!need(ji, "axes").is_string() || ji["axes"].get<std::string>() != model.axes(i))
      throw InputError(source + ": " + at + ".axes differ from the template's '" + model.axes(i) + "'.");
    const json& a = need(ji, "angles_deg");
    if (!a.is_array() || int(a.size()) != model.DofCount(i))
      throw InputError(source + ": " + at + ".angles_deg must have " + std::to_string(model.DofCount(i)) + " numbers.");
    for (int k = 0; k < model.DofCount(i); ++k) pose.angles[i][k] = number(a[k], at + ".angles_deg") * kDeg;
    if (ji.contains("inlier_ratio")) t.fit.segments[i].inlier_ratio = number(ji["inlier_ratio"], at + ".inlier_ratio");
  }
  t.fit.pose = pose;
  t.fit.world_from_joint = ForwardKinematics(model, pose);
  return t;
}

TrackedFrame LoadTrackedFrame(const KinematicModel& model, const std::string& path) {
  return ParseTrackedFrame(model, ReadFile(path), path);
}

void WriteTrackingSummary(const KinematicModel& model, const std::vector<TrackedFrame>& frames,
                          const TrackingRunInfo& info, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("tracking: cannot create the folder " + dir + " (" + ec.message() + ").");
  json j;
  j["format"] = "hullcap-tracking/1";
  j["session"] = info.session;
  j["template"] = info.template_path;
  j["template_provenance"] = {{"scan_session", info.provenance.scan_session},
                              {"scan_frame", info.provenance.scan_frame},
                              {"builder", info.provenance.builder},
                              {"created", info.provenance.created},
                              {"notes", info.provenance.notes}};
  j["fps"] = info.fps;
  j["first_frame"] = frames.empty() ? 0 : frames.front().frame;
  j["frame_count"] = frames.size();
  try {
    j["options"] = json::parse(info.options_json);
  } catch (const json::exception&) {
    j["options"] = json::object();
  }
  json joints = json::array();
  for (int i = 0; i < model.JointCount(); ++i)
    joints.push_back({{"name", model.name(i)},
                      {"parent", model.parent(i) < 0 ? json(nullptr) : json(model.name(model.parent(i)))},
                      {"axes", model.axes(i)}});
  j["joints"] = joints;
  int ok = 0, poor = 0, failed = 0;
  json list = json::array();
  std::ostringstream jcsv, acsv;
  jcsv << "frame,joint,x,y,z\n";
  acsv << "frame,joint,axes,angle1_deg,angle2_deg,angle3_deg,qw,qx,qy,qz\n";
  char buf[256];
  for (const TrackedFrame& t : frames) {
    const FrameFit& f = t.fit;
    ok += f.status == FitStatus::kOk;
    poor += f.status == FitStatus::kPoor;
    failed += f.status == FitStatus::kFailed;
    const std::string name = FrameName(t.frame) + ".json";
    list.push_back({{"frame", t.frame},
                    {"status", ToString(f.status)},
                    {"reason", f.reason},
                    {"inlier_ratio", Round(f.inlier_ratio, 1e-6)},
                    {"residual_mm", Round(1000 * f.residual_rms, 1e-4)},
                    {"file", name}});
    if (int(f.world_from_joint.size()) != model.JointCount() || int(f.pose.angles.size()) != model.JointCount())
      continue;
    for (int i = 0; i < model.JointCount(); ++i) {
      const Eigen::Vector3d p = f.world_from_joint[i].translation();
      std::snprintf(buf, sizeof buf, "%d,%s,%.6f,%.6f,%.6f\n", t.frame, model.name(i).c_str(), p.x(), p.y(), p.z());
      jcsv << buf;
      Eigen::Quaterniond q = MotionQuaternion(model, f.pose, i);
      if (q.w() < 0) q.coeffs() *= -1;
      const Eigen::Vector3d a = f.pose.angles[i] / kDeg;
      std::snprintf(buf, sizeof buf, "%d,%s,%s,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f\n", t.frame, model.name(i).c_str(),
                    model.axes(i).c_str(), a[0], a[1], a[2], q.w(), q.x(), q.y(), q.z());
      acsv << buf;
    }
  }
  j["frames_ok"] = ok;
  j["frames_poor"] = poor;
  j["frames_failed"] = failed;
  j["seconds"] = Round(info.seconds, 1e-3);
  j["frames"] = list;
  WriteFileAtomically((std::filesystem::path(dir) / "tracking.json").string(), j.dump(1) + "\n");
  WriteFileAtomically((std::filesystem::path(dir) / "joints.csv").string(), jcsv.str());
  WriteFileAtomically((std::filesystem::path(dir) / "angles.csv").string(), acsv.str());
}

// Doubles are printed as the shortest text that reads back to the same value, so the record is exact.
std::string TrackedFrameRecordJson(const TrackedFrame& t) {
  const FrameFit& f = t.fit;
  json j;
  j["frame"] = t.frame;
  j["hull"] = t.hull;
  j["status"] = ToString(f.status);
  j["reason"] = f.reason;
  j["inlier_ratio"] = f.inlier_ratio;
  j["residual_rms"] = f.residual_rms;
  j["data_explained"] = f.data_explained;
  j["root_candidates"] = f.root_candidates;
  j["hypotheses"] = f.hypotheses;
  j["recovered"] = f.recovered;
  j["from_start_pose"] = f.from_start_pose;
  const Eigen::Vector3d& r = f.pose.root_position;
  j["root_position"] = {r.x(), r.y(), r.z()};
  json angles = json::array();
  for (const Eigen::Vector3d& a : f.pose.angles) angles.push_back({a[0], a[1], a[2]});
  j["angles"] = angles;
  json world = json::array();
  for (const Eigen::Isometry3d& w : f.world_from_joint) {
    json m = json::array();
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 4; ++col) m.push_back(w.matrix()(row, col));
    world.push_back(m);
  }
  j["world_from_joint"] = world;
  return j.dump();
}

TrackedFrame TrackedFrameFromRecord(const std::string& json_text, const std::string& source) {
  TrackedFrame t;
  try {
    const json j = json::parse(json_text);
    t.frame = JsonInteger<int>(j.at("frame"), source + ": field 'frame'");
    t.hull = j.at("hull").get<std::string>();
    FrameFit& f = t.fit;
    f.status = ParseFitStatus(j.at("status").get<std::string>(), source);
    f.reason = j.at("reason").get<std::string>();
    f.inlier_ratio = j.at("inlier_ratio").get<double>();
    f.residual_rms = j.at("residual_rms").get<double>();
    f.data_explained = j.at("data_explained").get<double>();
    f.root_candidates = JsonInteger<int>(j.at("root_candidates"), source + ": field 'root_candidates'");
    f.hypotheses = JsonInteger<int>(j.at("hypotheses"), source + ": field 'hypotheses'");
    f.recovered = j.at("recovered").get<bool>();
    f.from_start_pose = j.at("from_start_pose").get<bool>();
    const json& r = j.at("root_position");
    f.pose.root_position = {r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>()};
    for (const json& a : j.at("angles")) f.pose.angles.emplace_back(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
    for (const json& m : j.at("world_from_joint")) {
      Eigen::Isometry3d w = Eigen::Isometry3d::Identity();
      for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 4; ++col) w.matrix()(row, col) = m.at(std::size_t(4 * row + col)).get<double>();
      f.world_from_joint.push_back(w);
    }
  } catch (const json::exception& e) {
    throw InputError(source + ": not a tracked frame record (" + e.what() + ")");
  }
  return t;
}

}  // namespace hullcap
