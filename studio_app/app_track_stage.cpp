#include "studio_app/app_track_stage.h"

#include "carve/mesh_io.h"
#include "carve/surface_cloud_io.h"
#include "icp/hierarchical_icp.h"
#include "icp/icp_model.h"
#include "rigs/input_error.h"
#include "rigs/session.h"
#include "skeleton/body_pose.h"
#include "skeleton/template_io.h"
#include "studio_app/app_progress.h"
#include "studio_app/export/bvh_writer.h"
#include "studio_app/export/motion_tables.h"
#include "studio_app/report/html_report.h"
#include "studio_app/report/scene_renderer.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace hullcap::app {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string Index6(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", i);
  return b;
}

std::string Fixed(double v, int decimals) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// ground_truth/joints.csv: frame -> joint -> world position.
std::map<int, std::map<std::string, Eigen::Vector3d>> ReadTrueJoints(const std::string& path) {
  std::map<int, std::map<std::string, Eigen::Vector3d>> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f, name, x, y, z;
    if (!std::getline(ss, f, ',') || !std::getline(ss, name, ',') || !std::getline(ss, x, ',') ||
        !std::getline(ss, y, ',') || !std::getline(ss, z, ','))
      continue;
    out[std::stoi(f)][name] = Eigen::Vector3d(std::stod(x), std::stod(y), std::stod(z));
  }
  return out;
}

// The segments whose direction the field reports (proximal joint -> distal joint).
struct EvalSegment {
  const char* label;
  const char* from;
  const char* to;
};
const EvalSegment kEvalSegments[] = {
    {"torso", "Hips", "Neck"},           {"left upper arm", "LeftArm", "LeftForeArm"},
    {"left forearm", "LeftForeArm", "LeftHand"}, {"right upper arm", "RightArm", "RightForeArm"},
    {"right forearm", "RightForeArm", "RightHand"}, {"left thigh", "LeftUpLeg", "LeftLeg"},
    {"left shin", "LeftLeg", "LeftFoot"},  {"right thigh", "RightUpLeg", "RightLeg"},
    {"right shin", "RightLeg", "RightFoot"}};

}  // namespace

TrackStageResult RunTrackStages(const std::string& session_dir, const std::string& template_path, bool report,
                                const std::string& stage_label) {
  TrackStageResult res;
  const Session session = Session::Open(session_dir);
  const BodyTemplate body = LoadTemplate(template_path);
  const IcpModel model = IcpModel::Prepare(body);
  const KinematicModel& km = model.kinematics();
  const int n = session.info().frame_count;
  res.frames = n;

  // Tracking: every frame on its own against the template (no drift), in parallel.
  std::cout << "\n== " << stage_label << " track: hierarchical rotation-only ICP, " << n << " frames\n" << std::flush;
  const auto t_track = Clock::now();
  std::vector<FrameFit> fits(static_cast<std::size_t>(n));
  std::vector<std::string> missing(static_cast<std::size_t>(n));
  const FrameFitOptions fit_options;
  ProgressBar bar("track");
  std::atomic<int> done{0};
  tbb::parallel_for(0, n, [&](int i) {
    const int frame = session.first_frame() + i;
    const std::string path = (fs::path(session_dir) / "hulls" / (Index6(frame) + "_surface.ply")).string();
    try {
      const SurfaceCloud cloud = LoadSurfaceCloud(path);
      fits[std::size_t(i)] = FitFrame(model, cloud.points, cloud.normals, fit_options);
    } catch (const InputError& e) {
      missing[std::size_t(i)] = e.what();
      fits[std::size_t(i)].status = FitStatus::kFailed;
      fits[std::size_t(i)].reason = std::string("no hull surface for this frame: ") + e.what();
    }
    bar.Update(++done, n);
  });
  bar.Finish();
  res.track_seconds = Since(t_track);
  for (const FrameFit& f : fits) {
    res.frames_ok += f.status == FitStatus::kOk;
    res.frames_flagged += f.status != FitStatus::kOk;
  }
  std::printf("  %d frames: %d ok, %d flagged, %.1f ms per frame (%.1f frames/s on this machine)\n", n, res.frames_ok,
              res.frames_flagged, 1000.0 * res.track_seconds / std::max(1, n), n / std::max(1e-9, res.track_seconds));
  int shown = 0;
  for (int i = 0; i < n && shown < 5; ++i)
    if (fits[std::size_t(i)].status != FitStatus::kOk) {
      std::printf("  frame %d flagged: %s\n", session.first_frame() + i, fits[std::size_t(i)].reason.c_str());
      ++shown;
    }

  // Export.
  std::cout << "\n== export: BVH, CSV, JSON\n";
  const auto t_export = Clock::now();
  exporting::AnimationClip clip;
  clip.fps = session.info().fps;
  for (int j = 0; j < km.JointCount(); ++j) {
    exporting::ClipJoint cj;
    cj.name = km.name(j);
    cj.parent = km.parent(j);
    cj.rest_position = km.world_from_fixed_neutral(j).translation();
    cj.rest_end = km.world_from_fixed_neutral(j) * km.BoneEndLocal(j);
    clip.joints.push_back(cj);
  }
  std::vector<exporting::JointAngles> angles;
  std::vector<exporting::FrameFit> fit_rows;
  for (int i = 0; i < n; ++i) {
    const FrameFit& f = fits[std::size_t(i)];
    const int frame = session.first_frame() + i;
    exporting::ClipFrame cf;
    cf.frame = frame;
    cf.valid = f.status != FitStatus::kFailed && !f.world_from_joint.empty();
    cf.status = f.status == FitStatus::kOk ? "ok" : f.reason;
    if (cf.valid) {
      cf.root_position = f.world_from_joint[0].translation();
      for (int j = 0; j < km.JointCount(); ++j)
        cf.world_rotation.emplace_back(f.world_from_joint[std::size_t(j)].linear() *
                                       km.world_from_fixed_neutral(j).linear().transpose());
      for (int j = 0; j < km.JointCount(); ++j) {
        exporting::JointAngles a;
        a.frame = frame;
        a.joint = km.name(j);
        a.axes = km.axes(j);
        for (int k = 0; k < km.DofCount(j); ++k) a.degrees.push_back(f.pose.angles[std::size_t(j)][k] * kRadToDeg);
        a.rotation = MotionQuaternion(km, f.pose, j);
        angles.push_back(a);
      }
    } else {
      cf.root_position = km.world_from_fixed_neutral(0).translation();
      cf.world_rotation.assign(std::size_t(km.JointCount()), Eigen::Quaterniond::Identity());
    }
    clip.frames.push_back(cf);
    fit_rows.push_back({frame, f.status == FitStatus::kOk, f.reason, f.residual_rms, f.inlier_ratio});
  }
  const fs::path export_dir = fs::path(session_dir) / "export";
  fs::create_directories(export_dir);
  exporting::WriteBvh(clip, (export_dir / "motion.bvh").string());
  exporting::WriteJointCentresCsv(clip, (export_dir / "joint_centres.csv").string());
  exporting::WriteJointAnglesCsv(angles, (export_dir / "joint_angles.csv").string());
  exporting::WriteFrameFitCsv(fit_rows, (export_dir / "fit.csv").string());
  exporting::WriteMotionJson(clip, angles, fit_rows, (export_dir / "motion.json").string());
  res.export_seconds = Since(t_export);
  std::printf("  %s/{motion.bvh, joint_centres.csv, joint_angles.csv, fit.csv, motion.json}\n", export_dir.c_str());

  // Accuracy against the simulator's ground truth.
  const std::string truth_path = (fs::path(session_dir) / "ground_truth" / "joints.csv").string();
  std::vector<report::HtmlTable> tables;
  if (fs::exists(truth_path)) {
    const auto truth = ReadTrueJoints(truth_path);
    std::map<std::string, std::pair<double, int>> joint_err;  // sum cm, count
    std::map<std::string, std::pair<double, int>> seg_err;    // sum deg^2, count
    double all_sum = 0;
    int all_count = 0;
    for (int i = 0; i < n; ++i) {
      const FrameFit& f = fits[std::size_t(i)];
      if (f.status == FitStatus::kFailed || f.world_from_joint.empty()) continue;
      auto it = truth.find(session.first_frame() + i);
      if (it == truth.end()) continue;
      for (int j = 0; j < km.JointCount(); ++j) {
        auto t = it->second.find(km.name(j));
        if (t == it->second.end()) continue;
        const double e = 100.0 * (f.world_from_joint[std::size_t(j)].translation() - t->second).norm();
        joint_err[km.name(j)].first += e;
        joint_err[km.name(j)].second += 1;
        all_sum += e;
        ++all_count;
      }
      for (const EvalSegment& s : kEvalSegments) {
        const int a = km.Find(s.from), b = km.Find(s.to);
        auto ta = it->second.find(s.from), tb = it->second.find(s.to);
        if (a < 0 || b < 0 || ta == it->second.end() || tb == it->second.end()) continue;
        const Eigen::Vector3d est =
            f.world_from_joint[std::size_t(b)].translation() - f.world_from_joint[std::size_t(a)].translation();
        const Eigen::Vector3d tru = tb->second - ta->second;
        const double c = std::max(-1.0, std::min(1.0, est.normalized().dot(tru.normalized())));
        const double deg = std::acos(c) * kRadToDeg;
        seg_err[s.label].first += deg * deg;
        seg_err[s.label].second += 1;
      }
    }
    if (all_count > 0) {
      res.mean_joint_error_cm = all_sum / all_count;
      report::HtmlTable seg{"Segment direction error against the ground truth (world frame)", {"segment", "RMSE (deg)"}, {}};
      std::ostringstream line;
      line << "tracking accuracy: mean joint-centre error " << Fixed(res.mean_joint_error_cm, 2) << " cm over "
           << all_count << " joint-frames";
      res.summary_lines.push_back(line.str());
      std::string segs = "segment direction RMSE (deg):";
      for (const EvalSegment& s : kEvalSegments) {
        auto e = seg_err.find(s.label);
        if (e == seg_err.end()) continue;
        const double rmse = std::sqrt(e->second.first / e->second.second);
        segs += std::string(" ") + s.label + " " + Fixed(rmse, 1) + ";";
        seg.rows.push_back({s.label, Fixed(rmse, 2)});
      }
      res.summary_lines.push_back(segs);
      report::HtmlTable jt{"Joint-centre error against the ground truth", {"joint", "mean (cm)"}, {}};
      for (const auto& [name, e] : joint_err) jt.rows.push_back({name, Fixed(e.first / e.second, 2)});
      tables.push_back(seg);
      tables.push_back(jt);
    }
  }
  res.summary_lines.push_back("tracked frames: " + std::to_string(res.frames_ok) + " ok, " +
                              std::to_string(res.frames_flagged) + " flagged of " + std::to_string(n));
  res.summary_lines.push_back("BVH: " + (export_dir / "motion.bvh").string());

  // Report.
  if (report) {
    std::cout << "\n== report: hull and fitted skeleton from several viewpoints, joint angles over time\n";
    const auto t_report = Clock::now();
    const fs::path report_dir = fs::path(session_dir) / "report";
    fs::create_directories(report_dir);
    report::HtmlPage page;
    page.title = "hullcap session report: " + fs::path(session_dir).filename().string();
    report::HtmlSection overview{"Session", {}, {}, {}};
    overview.paragraphs.push_back(std::to_string(n) + " frames at " + Fixed(session.info().fps, 1) + " fps, " +
                                  std::to_string(session.rig().CameraCount()) + " cameras; " +
                                  std::to_string(res.frames_ok) + " frames fitted ok, " +
                                  std::to_string(res.frames_flagged) + " flagged.");
    for (const std::string& l : res.summary_lines) overview.paragraphs.push_back(l);
    overview.tables = tables;
    page.sections.push_back(overview);

    report::HtmlSection views{"Hull and fitted skeleton", {}, {}, {}};
    const int picks[3] = {0, n / 2, n - 1};
    for (int pi = 0; pi < 3; ++pi) {
      const int i = picks[pi];
      const int frame = session.first_frame() + i;
      const FrameFit& f = fits[std::size_t(i)];
      report::Scene scene;
      const std::string mesh_path = (fs::path(session_dir) / "hulls" / (Index6(frame) + ".ply")).string();
      if (fs::exists(mesh_path)) {
        const HullMesh mesh = LoadMesh(mesh_path);
        report::SceneMesh sm;
        sm.vertices = mesh.vertices;
        sm.triangles = mesh.triangles;
        sm.opacity = 0.45;
        scene.meshes.push_back(sm);
      }
      if (!f.world_from_joint.empty()) {
        report::SceneBones bones;
        for (int j = 0; j < km.JointCount(); ++j) {
          const Eigen::Isometry3d& w = f.world_from_joint[std::size_t(j)];
          bones.bones.emplace_back(w.translation(), w * km.BoneEndLocal(j));
        }
        scene.skeletons.push_back(bones);
      }
      const Eigen::Vector3d centre = f.world_from_joint.empty() ? Eigen::Vector3d(0, 0, 1)
                                                                : Eigen::Vector3d(f.world_from_joint[0].translation());
      for (const report::SceneView& v : report::StandardViews(Eigen::Vector3d(centre.x(), centre.y(), 0.95), 4.0)) {
        if (v.name == "back") continue;
        const std::string name = "frame" + Index6(frame) + "_" + v.name + ".png";
        report::RenderScenePng(scene, v, 480, 480, (report_dir / name).string());
        views.images.emplace_back(name, "frame " + std::to_string(frame) + ", " + v.name + " (" + ToString(f.status) + ")");
      }
    }
    // The rig with the first frame's hull.
    {
      report::Scene scene;
      scene.rig = &session.rig();
      const std::string mesh_path = (fs::path(session_dir) / "hulls" / (Index6(session.first_frame()) + ".ply")).string();
      if (fs::exists(mesh_path)) {
        const HullMesh mesh = LoadMesh(mesh_path);
        report::SceneMesh sm;
        sm.vertices = mesh.vertices;
        sm.triangles = mesh.triangles;
        scene.meshes.push_back(sm);
      }
      report::SceneView v{"rig", -60.0, 35.0, 11.0, Eigen::Vector3d(0, 0, 1)};
      report::RenderScenePng(scene, v, 640, 480, (report_dir / "rig.png").string());
      views.images.emplace_back("rig.png", "the camera rig around the capture volume");
    }
    page.sections.push_back(views);

    report::HtmlSection plots{"Joint angles over time", {}, {}, {}};
    std::vector<double> x;
    for (int i = 0; i < n; ++i) x.push_back(session.first_frame() + i);
    for (const char* joint : {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm", "LeftUpLeg", "LeftLeg"}) {
      const int j = km.Find(joint);
      if (j < 0) continue;
      std::vector<report::PlotSeries> series;
      for (int k = 0; k < km.DofCount(j); ++k) {
        report::PlotSeries s{std::string(joint) + " " + km.axes(j)[std::size_t(k)], {}};
        for (int i = 0; i < n; ++i) {
          const FrameFit& f = fits[std::size_t(i)];
          s.values.push_back(f.pose.angles.empty() ? 0.0 : f.pose.angles[std::size_t(j)][k] * kRadToDeg);
        }
        series.push_back(s);
      }
      const std::string name = std::string("angles_") + joint + ".png";
      report::WriteLinePlotPng(std::string(joint) + " angles", "frame", "degrees", x, series, 640, 320,
                               (report_dir / name).string());
      plots.images.emplace_back(name, std::string(joint) + " (in its fixed frame's axis order)");
    }
    {
      report::PlotSeries resid{"residual (mm)", {}}, inl{"inlier ratio x100", {}};
      for (const FrameFit& f : fits) {
        resid.values.push_back(1000.0 * f.residual_rms);
        inl.values.push_back(100.0 * f.inlier_ratio);
      }
      report::WriteLinePlotPng("Fit per frame", "frame", "", x, {resid, inl}, 640, 320, (report_dir / "fit.png").string());
      plots.images.emplace_back("fit.png", "fit residual and inlier ratio per frame");
    }
    page.sections.push_back(plots);
    report::WriteHtml(page, (report_dir / "index.html").string());
    res.report_seconds = Since(t_report);
    res.summary_lines.push_back("report: " + (report_dir / "index.html").string());
    std::printf("  %s\n", (report_dir / "index.html").c_str());
  }
  res.ok = res.frames_ok > 0;
  return res;
}

}  // namespace hullcap::app
