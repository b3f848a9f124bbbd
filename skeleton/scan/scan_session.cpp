#include "skeleton/scan/scan_session.h"

#include "carve/mesh_io.h"
#include "carve/surface_cloud_io.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/occupancy_io.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "skeleton/humanoid.h"
#include "skeleton/scan/scan_picture.h"
#include "skeleton/template_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

namespace hullcap {

namespace fs = std::filesystem;

namespace {

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Px(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

const char* kKeyAndCarve =
    "run `hullcap key <session>` and then `hullcap carve <session> --voxel 0.005` first, so the scan has a hull";

// Frames with both an occupancy file and a surface cloud in the hull folder.
std::vector<int> HullFrames(const std::string& hull_dir) {
  std::vector<int> frames;
  std::error_code ec;
  if (!fs::is_directory(hull_dir, ec)) return frames;
  for (const auto& e : fs::directory_iterator(hull_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() != 10 || name.substr(6) != ".occ") continue;
    char* end = nullptr;
    const long f = std::strtol(name.c_str(), &end, 10);
    if (end != name.c_str() + 6) continue;
    if (fs::exists(hull_dir + "/" + name.substr(0, 6) + "_surface.ply", ec)) frames.push_back(int(f));
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

// Frames `hullcap carve` flagged (carve.json); empty when there is no readable carve.json.
std::map<int, std::string> FlaggedFrames(const std::string& hull_dir) {
  std::map<int, std::string> flagged;
  const std::string path = hull_dir + "/carve.json";
  std::error_code ec;
  if (!fs::exists(path, ec)) return flagged;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFile(path));
    if (!j.contains("frames") || !j["frames"].is_array()) return flagged;
    for (const auto& f : j["frames"]) {
      if (!f.is_object() || !f.value("flagged", false) || !f.contains("frame")) continue;
      flagged[f["frame"].get<int>()] = f.value("reason", std::string());
    }
  } catch (const std::exception&) {
    // An unreadable carve.json only loses the flags: every hull present stays a candidate.
  }
  return flagged;
}

}  // namespace

std::string ScanSessionOptions::Check() const {
  if (frame < -1) return "frame must be -1 (choose) or a frame number, not " + std::to_string(frame) + ".";
  if (picture_scale < 1 || picture_scale > 8) return "picture_scale must be 1..8, not " + std::to_string(picture_scale) + ".";
  if (const std::string b = builder.Check(); !b.empty()) return "builder: " + b;
  return "";
}

std::string ScanSessionOptions::ToJson() const {
  const TemplateBuilderOptions& b = builder;
  nlohmann::json j;
  j["format"] = "hullcap-scan-options/1";
  j["frame"] = frame;
  j["out"] = out;
  j["with_mesh"] = with_mesh;
  j["picture_scale"] = picture_scale;
  j["performer"] = performer;
  j["max_voxel_size"] = b.max_voxel_size;
  j["body"] = {{"scan_facing", Vec(b.body.scan_facing)},
               {"facing_tolerance_deg", b.body.facing_tolerance_deg},
               {"min_body_volume_m3", b.body.min_body_volume_m3},
               {"second_person_fraction", b.body.second_person_fraction},
               {"min_height", b.body.min_height},
               {"max_height", b.body.max_height},
               {"min_spread_ratio", b.body.min_spread_ratio},
               {"min_feet_offset", b.body.min_feet_offset},
               {"floor_is_boundary", b.body.floor_is_boundary}};
  j["features"] = {{"shin_probe_height", b.features.shin_probe_height},
                   {"min_crotch_height", b.features.min_crotch_height},
                   {"min_feet_gap_height", b.features.min_feet_gap_height},
                   {"arm_band_top", b.features.arm_band_top},
                   {"min_armpit_height", b.features.min_armpit_height},
                   {"min_defect_depth", b.features.min_defect_depth}};
  const ScanJointRatios& r = b.ratios;
  j["ratios"] = {{"shoulder_below_top", r.shoulder_below_top},
                 {"shoulder_half_separation", r.shoulder_half_separation},
                 {"head_joint_below_top", r.head_joint_below_top},
                 {"neck_below_top", r.neck_below_top},
                 {"spine_fraction", r.spine_fraction},
                 {"chest_fraction", r.chest_fraction},
                 {"upper_arm_fraction", r.upper_arm_fraction},
                 {"forearm_fraction", r.forearm_fraction},
                 {"hand_fraction", r.hand_fraction},
                 {"hand_length", r.hand_length},
                 {"hip_above_crotch_base", r.hip_above_crotch_base},
                 {"hip_above_crotch_width", r.hip_above_crotch_width},
                 {"hip_half_separation", r.hip_half_separation},
                 {"knee_fraction", r.knee_fraction},
                 {"knee_search", r.knee_search},
                 {"ankle_height", r.ankle_height},
                 {"spine_back", r.spine_back},
                 {"chest_back", r.chest_back},
                 {"neck_back", r.neck_back},
                 {"head_back", r.head_back},
                 {"axis_band", r.axis_band},
                 {"axis_skip_root", r.axis_skip_root},
                 {"axis_skip_tip", r.axis_skip_tip},
                 {"bend_min_deg", r.bend_min_deg},
                 {"bend_full_deg", r.bend_full_deg},
                 {"bend_exclude", r.bend_exclude}};
  j["segmentation"] = {{"arm_run_margin_px", b.segmentation.arm_run_margin_px},
                       {"neck_margin", b.segmentation.neck_margin}};
  const TemplatePlausibilityOptions& pl = b.plausibility;
  j["plausibility"] = {{"upper_arm", {pl.upper_arm_min, pl.upper_arm_max}},
                       {"forearm", {pl.forearm_min, pl.forearm_max}},
                       {"thigh", {pl.thigh_min, pl.thigh_max}},
                       {"shin", {pl.shin_min, pl.shin_max}},
                       {"max_side_difference", pl.max_side_difference},
                       {"refuse_side_difference", pl.refuse_side_difference},
                       {"refuse_outside", pl.refuse_outside},
                       {"max_unexplained", pl.max_unexplained}};
  return j.dump(1) + "\n";
}

std::string ScanFeaturesToJson(const TemplateBuildResult& r, int frame) {
  nlohmann::json j;
  j["format"] = "hullcap-scan-features/1";
  j["frame"] = frame;
  j["status"] = ToString(r.status);
  j["reason"] = r.reason;
  j["warnings"] = r.warnings;
  nlohmann::json plausibility = nlohmann::json::array();
  for (const PlausibilityFinding& f : r.plausibility.findings)
    plausibility.push_back({{"check", f.check}, {"message", f.message}, {"refused", f.refused}});
  j["plausibility"] = plausibility;
  j["height"] = r.height;
  j["surface_points"] = r.surface_points;
  j["kept_points"] = r.kept_points;
  j["body"] = {{"voxels", r.body.body_voxels},     {"volume_m3", r.body.body_volume_m3},
               {"bbox_min", Vec(r.body.bbox_min)}, {"bbox_max", Vec(r.body.bbox_max)},
               {"forward", Vec(r.body.forward)},   {"facing_error_deg", r.body.facing_error_deg}};
  // The frontal view's frame: pixel (u, v) <-> canonical l = l0 + u * pixel, z = z0 - v * pixel;
  // canonical (l, d, z) <-> world origin + l * left + d * forward + z * up.
  const FrontalView& v = r.view;
  const CanonicalVolume& c = r.volume;
  j["view"] = {{"cols", v.cols()}, {"rows", v.rows()}, {"pixel", v.pixel},
               {"l0", v.l0},       {"z0", v.z0},       {"world_origin", Vec(c.world_origin)},
               {"left", Vec(c.left)}, {"forward", Vec(c.forward)}, {"up", Vec(c.up)}};
  const SilhouetteFeatures& f = r.features;
  nlohmann::json fj;
  fj["status"] = ToString(f.status);
  fj["reason"] = f.reason;
  fj["top_row"] = f.top_row;
  fj["bottom_row"] = f.bottom_row;
  fj["bbox"] = {f.bbox.x, f.bbox.y, f.bbox.width, f.bbox.height};
  fj["head_top"] = Px(f.head_top);
  fj["neck_row"] = f.neck_row;
  fj["neck"] = {Px(f.neck[0]), Px(f.neck[1])};
  fj["crotch"] = Px(f.crotch);
  fj["armpit"] = {Px(f.armpit[0]), Px(f.armpit[1])};
  fj["shoulder_top"] = {Px(f.shoulder_top[0]), Px(f.shoulder_top[1])};
  fj["hand_tip"] = {Px(f.hand_tip[0]), Px(f.hand_tip[1])};
  fj["foot"] = {Px(f.foot[0]), Px(f.foot[1])};
  fj["convexity_defects"] = int(f.defects.size());
  j["features"] = fj;  // pixels (u right, v down), sides [left, right] of the performer
  nlohmann::json joints = nlohmann::json::object();
  if (r.ok()) {
    const KinematicModel& m = r.body_template.model;
    for (int i = 0; i < m.JointCount(); ++i)
      joints[m.name(i)] = {{"centre", Vec(m.joint(i).origin)}, {"bone_length", m.bone_length(i)}};
  } else if (r.joints.ok) {
    for (int i = 0; i < kHumanoidJointCount; ++i)
      joints[HumanoidJointName(HumanoidJoint(i))] = {{"centre", Vec(c.ToWorld(r.joints.joint[i]))}};
  }
  j["joints"] = joints;  // world metres
  nlohmann::json arms = nlohmann::json::array();
  for (const ArmAxis& a : r.joints.arm_axis)
    arms.push_back({{"length", a.axis.length},
                    {"bands", a.axis.centre.size()},
                    {"bend_deg", a.bend.angle_deg},
                    {"bent_weight", a.bent_weight},
                    {"tip", Vec(r.volume.ToWorld(a.axis.tip))}});
  j["arm_axes"] = arms;  // [left, right]: the arms' 3D axes (skeleton/scan/limb_axis.h)
  return j.dump(1) + "\n";
}

std::string ScanSessionResult::Summary() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s << "scan frame " << frame << " (" << frame_choice << ") of " << session_dir << "\n";
  if (!ok()) {
    s << "  the scan cannot be used: " << build.reason << "\n";
    for (const std::string& w : build.warnings) s << "  warning: " << w << "\n";
    return s.str();
  }
  s << "  " << build.Summary();
  s.precision(1);
  s << "  took " << seconds << " s\n";
  return s.str();
}

ScanSessionResult BuildSessionTemplate(const std::string& session_dir, const ScanSessionOptions& options,
                                       const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kStages = 4;
  auto step = [&](int done) {
    if (progress) progress(done, kStages);
  };
  if (const std::string p = options.Check(); !p.empty()) throw InputError("scan options: " + p);
  const Session session = Session::Open(session_dir);
  ScanSessionResult res;
  res.session_dir = session_dir;
  res.hull_dir = SessionLayout(session_dir).HullsDir();

  // The frame.
  const std::vector<int> frames = HullFrames(res.hull_dir);
  if (frames.empty())
    throw InputError("scan session " + session_dir + " has no hull (no <frame>.occ with its <frame>_surface.ply in " +
                     res.hull_dir + "): " + kKeyAndCarve + ".");
  const int middle = session.first_frame() + std::max(0, session.info().frame_count - 1) / 2;
  if (options.frame >= 0) {
    if (!std::binary_search(frames.begin(), frames.end(), options.frame))
      throw InputError("scan frame " + std::to_string(options.frame) + " has no hull (" + res.hull_dir + "/" +
                       FrameName(options.frame) + ".occ and " + FrameName(options.frame) + "_surface.ply): " +
                       kKeyAndCarve + " (or choose a frame that has one).");
    res.frame = options.frame;
    res.frame_choice = "requested";
  } else {
    const std::map<int, std::string> flagged = FlaggedFrames(res.hull_dir);
    std::vector<int> usable;
    for (int f : frames)
      if (!flagged.count(f)) usable.push_back(f);
    const std::vector<int>& pool = usable.empty() ? frames : usable;
    res.frame = pool.front();
    for (int f : pool)
      if (std::abs(f - middle) < std::abs(res.frame - middle)) res.frame = f;
    res.frame_choice = res.frame == middle ? "middle frame" : "usable hull nearest the middle frame";
    if (usable.empty()) res.frame_choice = "every hull was flagged by the carver; nearest the middle frame";
    if (flagged.count(res.frame)) res.build.warnings.push_back("the carver flagged this hull: " + flagged.at(res.frame));
  }
  step(1);

  // The hull.
  const HullFiles hull_files(res.hull_dir);
  const OccupancyGrid hull = LoadOccupancy(hull_files.Occupancy(res.frame));
  const SurfaceCloud surface = LoadSurfaceCloud(hull_files.Surface(res.frame));
  TemplateMesh mesh;
  std::error_code ec;
  if (options.with_mesh && fs::exists(hull_files.Mesh(res.frame), ec)) {
    const HullMesh m = LoadMesh(hull_files.Mesh(res.frame));
    mesh.vertices = m.vertices;
    mesh.triangles = m.triangles;
  }
  step(2);

  // The template.
  const std::vector<std::string> carve_warnings = res.build.warnings;
  res.build = BuildTemplateFromScan(hull, surface.points, surface.normals, options.builder,
                                    mesh.empty() ? nullptr : &mesh);
  res.build.warnings.insert(res.build.warnings.begin(), carve_warnings.begin(), carve_warnings.end());
  step(3);

  // The outputs.
  res.template_path = options.out.empty() ? SessionLayout(session_dir).TemplatePath() : options.out;
  res.out_dir = fs::path(res.template_path).parent_path().string();
  if (res.out_dir.empty()) res.out_dir = ".";
  fs::create_directories(res.out_dir, ec);
  if (ec) throw InputError("cannot create the template folder " + res.out_dir + ": " + ec.message() + ".");
  if (res.ok()) {
    BodyTemplate& t = res.build.body_template;
    t.provenance.scan_session = session_dir;
    t.provenance.scan_frame = res.frame;
    t.provenance.builder = "hullcap scan 0.1.0 (" + t.provenance.builder + ")";
    t.provenance.performer = options.performer;
    SaveTemplate(t, res.template_path);
    res.written.push_back(res.template_path);
  } else {
    res.template_path.clear();
  }
  SaveScanPicture(res.build, res.out_dir + "/scan.png", options.picture_scale);
  res.written.push_back(res.out_dir + "/scan.png");
  WriteFileAtomically(res.out_dir + "/scan_features.json", ScanFeaturesToJson(res.build, res.frame));
  res.written.push_back(res.out_dir + "/scan_features.json");
  WriteFileAtomically(res.out_dir + "/scan_options.json", options.ToJson());
  res.written.push_back(res.out_dir + "/scan_options.json");
  RemoveLeftoverTemporaries(res.out_dir);  // of an earlier run that was killed while writing
  step(4);
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace hullcap
