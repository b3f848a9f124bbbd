#include "studio_app/app_session_report.h"

#include "carve/mesh_io.h"
#include "icp/tracking_accuracy.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "studio_app/app_tracked_session.h"
#include "studio_app/report/html_report.h"
#include "studio_app/report/scene_renderer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

namespace hullcap::app {
namespace fs = std::filesystem;

namespace {
using json = nlohmann::json;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string Fixed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// A statistics file of an earlier stage, or null with the reason on the page.
json ReadJsonOrNull(const fs::path& path, std::string* why) {
  if (!fs::exists(path)) {
    *why = path.filename().string() + " not found (" + path.string() + ")";
    return nullptr;
  }
  try {
    return json::parse(ReadFile(path.string()));
  } catch (const std::exception& e) {
    *why = path.string() + " is unreadable: " + e.what();
    return nullptr;
  }
}

double Num(const json& j, const char* key, double fallback = 0) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}
std::string Str(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

report::HtmlSection CaptureSection(const Session& session) {
  report::HtmlSection s{"Capture", {}, {}, {}};
  const SessionCheck check = session.Check();
  s.paragraphs.push_back(std::to_string(session.info().frame_count) + " frames at " + Fixed(session.info().fps, 2) +
                         " fps from " + std::to_string(session.rig().CameraCount()) + " cameras (rig '" +
                         session.rig().name + "'); " + std::to_string(check.frames_present) + " of " +
                         std::to_string(check.frames_expected) + " camera images present.");
  if (!check.issues.empty()) {
    report::HtmlTable t{"Missing or unreadable camera images (dropped frames)", {"camera", "frame", "problem"}, {}};
    for (std::size_t i = 0; i < check.issues.size() && i < 50; ++i)
      t.rows.push_back({check.issues[i].camera, std::to_string(check.issues[i].index), check.issues[i].problem});
    if (check.issues.size() > 50) t.caption += " (the first 50 of " + std::to_string(check.issues.size()) + ")";
    s.tables.push_back(t);
  }
  json extra;
  try {
    extra = json::parse(session.info().extra_json);
  } catch (const std::exception&) {
  }
  if (extra.is_object() && extra.contains("capture") && extra["capture"].is_object()) {
    const json& c = extra["capture"];
    s.paragraphs.push_back("Recorded through the acquisition layer: recording " + Str(c, "recording") + " (" +
                           Str(c, "recording_state") + "), pixel format " + Str(c, "pixel_format") + ", " +
                           Fixed(Num(c, "framesets"), 0) + " framesets, " + Fixed(Num(c, "frames_missing"), 0) +
                           " camera frames missing.");
    if (c.contains("stats") && c["stats"].is_object() && c["stats"].contains("cameras") && c["stats"]["cameras"].is_array()) {
      report::HtmlTable t{"Per-camera acquisition statistics", {"camera", "completed", "failed", "underruns", "fps"}, {}};
      for (const json& cam : c["stats"]["cameras"])
        t.rows.push_back({Str(cam, "name"), Fixed(Num(cam, "completed"), 0), Fixed(Num(cam, "failed"), 0),
                          Fixed(Num(cam, "underruns"), 0), Fixed(Num(cam, "fps"), 2)});
      s.tables.push_back(t);
    }
  } else {
    s.paragraphs.push_back("No acquisition statistics (the session was not converted from a recording).");
  }
  return s;
}

report::HtmlSection KeyingSection(const Session& session) {
  report::HtmlSection s{"Keying", {}, {}, {}};
  std::string why;
  const json k = ReadJsonOrNull(SessionLayout(session.dir()).KeyingReport(), &why);
  if (k.is_null() || !k.contains("cameras") || !k["cameras"].is_array()) {
    s.paragraphs.push_back(why.empty() ? "keying.json lists no cameras." : why);
    return s;
  }
  report::HtmlTable t{"Keyer per camera", {"camera", "mode", "tuning", "flagged frames", "warnings"}, {}};
  int flagged = 0;
  for (const json& c : k["cameras"]) {
    std::string warnings;
    if (c.contains("warnings") && c["warnings"].is_array())
      for (const json& w : c["warnings"])
        if (w.is_string()) warnings += (warnings.empty() ? "" : "; ") + w.get<std::string>();
    flagged += int(Num(c, "flagged_frames"));
    t.rows.push_back({Str(c, "name"), Str(c, "mode"), Str(c, "tuning"), Fixed(Num(c, "flagged_frames"), 0), warnings});
  }
  s.paragraphs.push_back(std::to_string(k["cameras"].size()) + " cameras keyed, " + std::to_string(flagged) +
                         " camera frames flagged (empty, all-foreground, too dark or the wrong size).");
  s.tables.push_back(t);
  return s;
}

report::HtmlSection CarvingSection(const Session& session, const fs::path& out_dir, int* images) {
  report::HtmlSection s{"Carving", {}, {}, {}};
  std::string why;
  const json c = ReadJsonOrNull(SessionLayout(session.dir()).Hulls().Index(), &why);
  if (c.is_null() || !c.contains("frames") || !c["frames"].is_array()) {
    s.paragraphs.push_back(why.empty() ? "carve.json lists no frames." : why);
    return s;
  }
  std::vector<double> x;
  report::PlotSeries volume{"hull volume (litres)", {}}, ms{"carve time (ms)", {}};
  report::HtmlTable flagged{"Flagged hulls", {"frame", "status", "reason", "suspect camera"}, {}};
  std::map<std::string, double> disagreement;
  for (const json& f : c["frames"]) {
    x.push_back(Num(f, "frame"));
    volume.values.push_back(1000 * Num(f, "volume_m3"));
    ms.values.push_back(Num(f, "carve_ms"));
    if (f.contains("flagged") && f["flagged"].is_boolean() && f["flagged"].get<bool>())
      flagged.rows.push_back({Fixed(Num(f, "frame"), 0), Str(f, "status"), Str(f, "reason"), Str(f, "suspect_camera")});
    if (f.contains("cameras") && f["cameras"].is_array())
      for (const json& cam : f["cameras"]) disagreement[Str(cam, "camera")] += Num(cam, "disagreement");
  }
  const double voxel = c.contains("grid") ? Num(c["grid"], "voxel_size") : 0;
  s.paragraphs.push_back(Fixed(Num(c, "frames_carved"), 0) + " hulls carved at " + Fixed(100 * voxel, 1) +
                         " cm voxels, " + Fixed(Num(c, "frames_flagged"), 0) + " flagged.");
  if (!disagreement.empty()) {
    auto worst = std::max_element(disagreement.begin(), disagreement.end(),
                                  [](const auto& a, const auto& b) { return a.second < b.second; });
    s.paragraphs.push_back("Camera disagreeing most with the others: " + worst->first + " (mean disagreement " +
                           Fixed(worst->second / std::max<std::size_t>(1, c["frames"].size()), 4) + ").");
  }
  if (!flagged.rows.empty()) s.tables.push_back(flagged);
  if (!x.empty()) {
    report::WriteLinePlotPng("Hull per frame", "frame", "", x, {volume, ms}, 640, 320, (out_dir / "hulls.png").string());
    s.images.emplace_back("hulls.png", "hull volume and carving time per frame");
    ++*images;
  }
  return s;
}

std::vector<int> DefaultFrames(const std::vector<TrackedFrame>& frames) {
  std::vector<int> out;
  if (frames.empty()) return out;
  out = {frames.front().frame, frames[frames.size() / 2].frame, frames.back().frame};
  // The worst fit, which is the frame an operator wants to look at.
  const TrackedFrame* worst = nullptr;
  for (const TrackedFrame& t : frames)
    if (!t.fit.world_from_joint.empty() && (!worst || t.fit.inlier_ratio < worst->fit.inlier_ratio)) worst = &t;
  if (worst) out.push_back(worst->frame);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

std::string SessionReportOptions::Check() const {
  if (image_size < 64 || image_size > 4096) return "image_size must be between 64 and 4096 pixels";
  return "";
}

std::string SessionReportResult::Summary() const {
  std::string s = "report: " + index_html + " (" + std::to_string(images) + " images, " + Fixed(seconds, 1) + " s); " +
                  std::to_string(frames_tracked) + " frames tracked, " + std::to_string(frames_ok) + " ok, " +
                  std::to_string(frames_flagged) + " flagged";
  if (mean_joint_error_cm >= 0) s += "; mean joint-centre error " + Fixed(mean_joint_error_cm, 2) + " cm";
  return s;
}

SessionReportResult WriteSessionReport(const std::string& session_dir, const SessionReportOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("report options: " + err);
  const auto t0 = std::chrono::steady_clock::now();
  const Session session = Session::Open(session_dir);
  const TrackedSession tracked = LoadTrackedSession(session, options.tracking_dir, options.template_path, "report");
  const KinematicModel& km = tracked.body.model;
  const fs::path out_dir = fs::absolute(options.out_dir.empty() ? fs::path(session_dir) / "report" : fs::path(options.out_dir));
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError("report: cannot create the folder " + out_dir.string() + " (" + ec.message() + ").");

  SessionReportResult res;
  std::map<int, const TrackedFrame*> by_frame;
  for (const TrackedFrame& t : tracked.frames) {
    by_frame[t.frame] = &t;
    ++res.frames_tracked;
    res.frames_ok += t.fit.status == FitStatus::kOk;
    res.frames_flagged += t.fit.status != FitStatus::kOk;
  }

  report::HtmlPage page;
  page.title = "hullcap session report: " + fs::path(session_dir).filename().string();
  page.sections.push_back(CaptureSection(session));
  page.sections.push_back(KeyingSection(session));
  page.sections.push_back(CarvingSection(session, out_dir, &res.images));

  // Tracking: status, flagged frames, fit over time, accuracy.
  report::HtmlSection track{"Tracking", {}, {}, {}};
  track.paragraphs.push_back(std::to_string(res.frames_tracked) + " frames tracked with template " +
                             tracked.template_path + ": " + std::to_string(res.frames_ok) + " ok, " +
                             std::to_string(res.frames_flagged) + " flagged; " +
                             std::to_string(session.info().frame_count - res.frames_tracked) + " frames without a pose.");
  report::HtmlTable flagged{"Flagged fits", {"frame", "status", "reason", "inlier ratio", "residual (mm)"}, {}};
  for (const TrackedFrame& t : tracked.frames)
    if (t.fit.status != FitStatus::kOk && flagged.rows.size() < 50)
      flagged.rows.push_back({std::to_string(t.frame), ToString(t.fit.status), t.fit.reason, Fixed(t.fit.inlier_ratio, 3),
                              Fixed(1000 * t.fit.residual_rms, 2)});
  if (!flagged.rows.empty()) track.tables.push_back(flagged);
  std::vector<double> x;
  for (const TrackedFrame& t : tracked.frames) x.push_back(t.frame);
  {
    report::PlotSeries resid{"residual (mm)", {}}, inl{"inlier ratio x100", {}};
    for (const TrackedFrame& t : tracked.frames) {
      resid.values.push_back(1000.0 * t.fit.residual_rms);
      inl.values.push_back(100.0 * t.fit.inlier_ratio);
    }
    report::WriteLinePlotPng("Fit per frame", "frame", "", x, {resid, inl}, 640, 320, (out_dir / "fit.png").string());
    track.images.emplace_back("fit.png", "fit residual and inlier ratio per frame");
    ++res.images;
  }
  const fs::path truth = SessionLayout(session_dir).TruthJoints();
  if (fs::exists(truth)) {
    const TrackingAccuracy acc = CompareWithTruth(km, tracked.frames, LoadTruthJoints(truth.string()));
    if (acc.frames > 0) {
      res.mean_joint_error_cm = acc.joint_centre_mean_cm;
      std::istringstream lines(acc.Table());
      for (std::string l; std::getline(lines, l);) res.accuracy_lines.push_back(l);
      report::HtmlTable seg{"Segment direction error against the simulator's ground truth (world frame, " +
                                std::to_string(acc.frames) + " frames)",
                            {"segment", "RMSE (deg)", "mean (deg)", "max (deg)"}, {}};
      for (const SegmentAccuracy& a : acc.segments)
        if (a.frames)
          seg.rows.push_back({a.label, Fixed(a.direction_rmse_deg, 2), Fixed(a.direction_mean_deg, 2), Fixed(a.direction_max_deg, 2)});
      report::HtmlTable jt{"Joint-centre error against the ground truth (mean " + Fixed(acc.joint_centre_mean_cm, 2) + " cm)",
                           {"joint", "mean (cm)", "max (cm)"}, {}};
      for (const JointAccuracy& j : acc.joints)
        if (j.frames) jt.rows.push_back({j.name, Fixed(j.mean_cm, 2), Fixed(j.max_cm, 2)});
      track.tables.push_back(seg);
      track.tables.push_back(jt);
    }
  }
  page.sections.push_back(track);

  // Hull and fitted skeleton from several viewpoints.
  report::HtmlSection views{"Hull and fitted skeleton", {}, {}, {}};
  const std::vector<int> picks = options.frames.empty() ? DefaultFrames(tracked.frames) : options.frames;
  for (int frame : picks) {
    auto it = by_frame.find(frame);
    if (it == by_frame.end()) {
      views.paragraphs.push_back("Frame " + std::to_string(frame) + " has no pose; not rendered.");
      continue;
    }
    const TrackedFrame& t = *it->second;
    report::Scene scene;
    const fs::path mesh_path = SessionLayout(session_dir).Hulls().Mesh(frame);
    if (fs::exists(mesh_path)) {
      const HullMesh mesh = LoadMesh(mesh_path.string());
      report::SceneMesh sm;
      sm.vertices = mesh.vertices;
      sm.triangles = mesh.triangles;
      sm.opacity = 0.45;
      scene.meshes.push_back(sm);
    } else {
      views.paragraphs.push_back("Frame " + std::to_string(frame) + ": no hull mesh (" + mesh_path.string() +
                                 "); the skeleton is drawn alone.");
    }
    if (!t.fit.world_from_joint.empty()) {
      report::SceneBones bones;
      for (int j = 0; j < km.JointCount(); ++j) {
        const Eigen::Isometry3d& w = t.fit.world_from_joint[std::size_t(j)];
        bones.bones.emplace_back(w.translation(), w * km.BoneEndLocal(j));
      }
      scene.skeletons.push_back(bones);
    }
    const Eigen::Vector3d c = t.fit.world_from_joint.empty() ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(t.fit.world_from_joint[0].translation());
    for (const report::SceneView& v : report::StandardViews(Eigen::Vector3d(c.x(), c.y(), 0.95), 4.0)) {
      if (v.name == "back") continue;
      const std::string name = "frame" + FrameName(frame) + "_" + v.name + ".png";
      report::RenderScenePng(scene, v, options.image_size, options.image_size, (out_dir / name).string());
      views.images.emplace_back(name, "frame " + std::to_string(frame) + ", " + v.name + " (" + ToString(t.fit.status) + ")");
      ++res.images;
    }
  }
  {
    report::Scene scene;
    scene.rig = &session.rig();
    const fs::path mesh_path = SessionLayout(session_dir).Hulls().Mesh(tracked.frames.front().frame);
    if (fs::exists(mesh_path)) {
      const HullMesh mesh = LoadMesh(mesh_path.string());
      report::SceneMesh sm;
      sm.vertices = mesh.vertices;
      sm.triangles = mesh.triangles;
      scene.meshes.push_back(sm);
    }
    report::SceneView v{"rig", -60.0, 35.0, 11.0, Eigen::Vector3d(0, 0, 1)};
    report::RenderScenePng(scene, v, 640, 480, (out_dir / "rig.png").string());
    views.images.emplace_back("rig.png", "the camera rig around the capture volume");
    ++res.images;
  }
  page.sections.push_back(views);

  report::HtmlSection plots{"Joint angles over time", {}, {}, {}};
  for (const std::string& joint : options.plot_joints) {
    const int j = km.Find(joint);
    if (j < 0) {
      plots.paragraphs.push_back("The template has no joint '" + joint + "'.");
      continue;
    }
    std::vector<report::PlotSeries> series;
    for (int k = 0; k < km.DofCount(j); ++k) {
      report::PlotSeries s{joint + " " + km.axes(j)[std::size_t(k)], {}};
      for (const TrackedFrame& t : tracked.frames)
        s.values.push_back(t.fit.pose.angles.empty() ? 0.0 : t.fit.pose.angles[std::size_t(j)][k] * kRadToDeg);
      series.push_back(s);
    }
    const std::string name = "angles_" + joint + ".png";
    report::WriteLinePlotPng(joint + " angles", "frame", "degrees", x, series, 640, 320, (out_dir / name).string());
    plots.images.emplace_back(name, joint + " (degrees, in its fixed frame's axis order " + km.axes(j) + ")");
    ++res.images;
  }
  page.sections.push_back(plots);
  res.index_html = (out_dir / "index.html").string();
  report::WriteHtml(page, res.index_html);
  nlohmann::ordered_json used;
  used["format"] = "hullcap-report-options/1";
  used["tracking_dir"] = tracked.tracking_dir;
  used["template"] = tracked.template_path;
  used["frames"] = picks;
  used["plot_joints"] = options.plot_joints;
  used["image_size"] = options.image_size;
  WriteFileAtomically((out_dir / "report_options.json").string(), used.dump(2) + "\n");
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace hullcap::app
