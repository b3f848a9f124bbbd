// Tracking accuracy on simulated sessions (after hullcap simulate, key and carve): the hierarchical
// ICP against the simulator's ground truth, per segment and motion, beside a plain per-segment rigid
// ICP with PCL. Not a unit test (minutes of work); docs/icp.md lists the figures and the commands.
//
//   icp_accuracy --scan <scan session> [--scan-frame F] [--template [NAME=]T ...] [--paper] [--track] [--pcl]
//                [--hinge-axes-across-bend] [--joints] [--per-frame] [--skip-gt] [--from-truth] [--frames A-B] [--set NAME=VALUE ...]
//                <sessions...>
//
// --scan builds the ground-truth template (true joint centres of the scan pose, the scan's carved
// hull surface labelled by the skin's true vertex labels); --template also tracks with a template
// file (e.g. from hullcap scan; repeatable, NAME=T names its column); --hinge-axes-across-bend gives that template's bent elbows and knees
// their axis across the bend (the template's share of a forearm's error); --joints adds a row per joint centre; --paper adds the hierarchy without the articulated refinement;
// --track adds tracking mode (each frame from the previous one's pose); --per-frame lists every frame
// that is not ok or has a segment off by more than 10 degrees (its root and pelvis errors, the
// segments off, the reason); --skip-gt runs the --template template only; --from-truth also starts
// every frame at its true pose and lists that pose itself (a wrong answer from there is the score's
// fault, not the search's); --frames limits the frames; --set changes a frame fit option.
// Frames whose hull the carver flagged as cut off by the capture volume (hulls/carve.json,
// "touches_boundary") are counted apart, and the "inside the volume" rows leave them out.
#include "icp/hierarchical_icp.h"
#include "icp/icp_model.h"
#include "tests/support/pcl_baseline.h"
#include "icp/track_session.h"
#include "icp/tracking_accuracy.h"
#include "session/session.h"
#include "skeleton/forward_kinematics.h"
#include "skeleton/template_io.h"
#include "tests/bench/icp_bench_support.h"

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

namespace fs = std::filesystem;
using namespace hullcap;

namespace {

struct Frames {
  std::vector<int> index;
  std::vector<std::vector<Eigen::Vector3f>> points, normals;
  std::set<int> at_boundary;                  // frames whose hull the carver flagged as cut by the volume
  std::map<int, std::string> boundary_faces;  // those frames' faces ("+y", ...)
};

int g_first = -1, g_last = -1;  // --frames A-B: only these

Frames LoadFrames(const std::string& session_dir) {
  const Session s = Session::Open(session_dir);
  Frames f;
  for (int i = s.first_frame(); i < s.end_frame(); ++i) {
    if (g_first >= 0 && (i < g_first || i > g_last)) continue;
    std::vector<Eigen::Vector3f> p, n;
    std::string file, why;
    if (!LoadHullSurface((fs::path(session_dir) / "hulls").string(), i, &p, &n, &file, &why)) {
      std::fprintf(stderr, "  %s\n", why.c_str());
      continue;
    }
    f.index.push_back(i);
    f.points.push_back(std::move(p));
    f.normals.push_back(std::move(n));
  }
  // The carver's verdict: a hull that reaches a face of the capture volume is cut off there (the
  // performer was partly outside it), so no fit can match the truth beyond it.
  const fs::path summary = fs::path(session_dir) / "hulls" / "carve.json";
  if (fs::exists(summary)) {
    const nlohmann::json j = nlohmann::json::parse(ReadFile(summary.string()));
    for (const nlohmann::json& fr : j.value("frames", nlohmann::json::array())) {
      if (fr.value("status", std::string()) != "touches_boundary") continue;
      const int frame = fr.value("frame", -1);
      std::string faces;
      for (const nlohmann::json& face : fr.value("touched_faces", nlohmann::json::array()))
        faces += (faces.empty() ? "" : " ") + face.get<std::string>();
      f.at_boundary.insert(frame);
      f.boundary_faces[frame] = faces;
    }
  }
  return f;
}

const Frames* g_frames = nullptr;  // the session being measured (its boundary frames)

struct Run {
  std::string method;
  TrackingAccuracy acc;
  TrackingAccuracy acc_ok;  // frames flagged ok only
  double ms_per_frame = 0;  // wall clock, frames in parallel
  int ok = 0, poor = 0, failed = 0;
  // The frames inside the capture volume (the carver did not flag their hull as cut off).
  TrackingAccuracy inside_ok;  // of those, the frames flagged ok
  int inside_ok_count = 0, inside_poor = 0, inside_failed = 0, at_boundary = 0;
};

bool g_joints = false;     // --joints: one row per joint centre in the tables
bool g_per_frame = false;  // --per-frame: one line per frame that is not ok or is off by > 10 degrees

// Per-frame figures against the truth: status, figures, root error and the segments off by > 10 degrees.
void PrintFrames(const std::string& method, const KinematicModel& km, const std::vector<TrackedFrame>& out,
                 const TruthJoints& truth) {
  if (!g_per_frame) return;
  std::printf("\nper frame, %s (not ok, or a segment off by more than 10 degrees)\n", method.c_str());
  for (const TrackedFrame& t : out) {
    TrackedFrame copy = t;
    if (copy.fit.status == FitStatus::kFailed) copy.fit.status = FitStatus::kPoor;
    const TrackingAccuracy a = CompareWithTruth(km, {copy}, truth);
    std::string bad;
    for (const SegmentAccuracy& s : a.segments)
      if (s.frames && s.direction_max_deg > 10) {
        char b[64];
        std::snprintf(b, sizeof b, " %s %.0f", s.label.c_str(), s.direction_max_deg);
        bad += b;
      }
    if (t.fit.status == FitStatus::kOk && bad.empty()) continue;
    double root_cm = -1;
    const auto it = truth.find(t.frame);
    if (it != truth.end() && it->second.count(km.name(0)) && !t.fit.world_from_joint.empty())
      root_cm = 100 * (t.fit.world_from_joint[0].translation() - it->second.at(km.name(0))).norm();
    // The pelvis: its up (Hips -> Spine) and its across (right hip -> left hip) against the truth.
    double up_deg = -1, across_deg = -1;
    if (it != truth.end() && !t.fit.world_from_joint.empty()) {
      const auto& tj = it->second;
      auto pos = [&](const char* n) { return t.fit.world_from_joint[km.Find(n)].translation(); };
      auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 57.29577951308232;
      };
      if (tj.count("Spine") && tj.count("LeftUpLeg") && tj.count("RightUpLeg")) {
        up_deg = angle(pos("Spine") - pos("Hips"), tj.at("Spine") - tj.at("Hips"));
        across_deg = angle(pos("LeftUpLeg") - pos("RightUpLeg"), tj.at("LeftUpLeg") - tj.at("RightUpLeg"));
      }
    }
    std::string boundary;
    if (g_frames && g_frames->boundary_faces.count(t.frame))
      boundary = " [hull cut at the volume's " + g_frames->boundary_faces.at(t.frame) + "]";
    std::printf("  %4d %-6s in %.2f ex %.2f root %.1f cm up %.0f across %.0f joints %.1f cm%s%s |%s | %s\n", t.frame,
                ToString(t.fit.status), t.fit.inlier_ratio, t.fit.data_explained, root_cm, up_deg, across_deg,
                a.joint_centre_mean_cm,
                t.fit.recovered ? " rec" : "", boundary.c_str(), bad.c_str(), t.fit.reason.c_str());
  }
}

// The figures of one method's run over the frames (timed from t0).
Run Summarise(const std::string& method, const IcpModel& model, const std::vector<TrackedFrame>& out,
              std::chrono::steady_clock::time_point t0, const TruthJoints& truth) {
  Run r;
  r.method = method;
  r.ms_per_frame = 1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                   std::max<std::size_t>(1, out.size());
  for (const TrackedFrame& t : out) {
    r.ok += t.fit.status == FitStatus::kOk;
    r.poor += t.fit.status == FitStatus::kPoor;
    r.failed += t.fit.status == FitStatus::kFailed;
  }
  r.acc = CompareWithTruth(model.kinematics(), out, truth);
  r.acc_ok = CompareWithTruth(model.kinematics(), out, truth, false);
  std::vector<TrackedFrame> inside;
  for (const TrackedFrame& t : out) {
    if (g_frames && g_frames->at_boundary.count(t.frame)) {
      ++r.at_boundary;
      continue;
    }
    inside.push_back(t);
    r.inside_ok_count += t.fit.status == FitStatus::kOk;
    r.inside_poor += t.fit.status == FitStatus::kPoor;
    r.inside_failed += t.fit.status == FitStatus::kFailed;
  }
  r.inside_ok = CompareWithTruth(model.kinematics(), inside, truth, false);
  PrintFrames(method, model.kinematics(), out, truth);
  return r;
}

Run TrackAll(const std::string& method, const IcpModel& model, const Frames& f, const FrameFitOptions& o,
             const TruthJoints& truth, bool from_truth = false) {
  std::vector<TrackedFrame> out(f.index.size());
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(0, int(f.index.size()), [&](int i) {
    out[i].frame = f.index[i];
    const auto it = truth.find(f.index[i]);
    if (from_truth && it != truth.end()) {
      const BodyPose start = bench::PoseFromTruthJoints(model.kinematics(), it->second);
      out[i].fit = FitFrame(model, f.points[i], f.normals[i], o, &start);
    } else {
      out[i].fit = FitFrame(model, f.points[i], f.normals[i], o);
    }
  });
  return Summarise(method, model, out, t0, truth);
}

// Tracking mode: frames in order, each from the previous frame's pose when that one was ok.
Run TrackSequential(const std::string& method, const IcpModel& model, const Frames& f, const FrameFitOptions& o,
                    const TruthJoints& truth) {
  std::vector<TrackedFrame> out(f.index.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < f.index.size(); ++i) {
    const BodyPose* start = i > 0 && out[i - 1].fit.status == FitStatus::kOk ? &out[i - 1].fit.pose : nullptr;
    out[i].frame = f.index[i];
    out[i].fit = FitFrame(model, f.points[i], f.normals[i], o, start);
  }
  return Summarise(method, model, out, t0, truth);
}

// PCL baseline: each segment on its own from the neutral template placed by `root` (per frame).
Run PclAll(const std::string& method, const IcpModel& model, const Frames& f, const TruthJoints& truth,
           const std::vector<Eigen::Isometry3d>& root_motion) {
  const KinematicModel& km = model.kinematics();
  std::vector<TrackedFrame> out(f.index.size());
  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(0, int(f.index.size()), [&](int i) {
    std::vector<Eigen::Isometry3d> init(km.JointCount());
    for (int j = 0; j < km.JointCount(); ++j) init[j] = root_motion[i] * km.world_from_fixed_neutral(j);
    const PclBaselineResult r = FitSegmentsWithPcl(model, f.points[i], init, PclBaselineOptions{});
    out[i].frame = f.index[i];
    out[i].fit.status = FitStatus::kOk;
    out[i].fit.world_from_joint = r.world_from_joint;
  });
  Run r;
  r.method = method;
  r.ms_per_frame = 1000 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                   std::max<std::size_t>(1, f.index.size());
  r.ok = int(out.size());
  r.acc = CompareWithTruth(km, out, truth);
  r.acc_ok = r.acc;  // the baseline flags nothing
  return r;
}

// The worst direction RMSE of the target segments: torso, upper arms, forearms, thighs, shins.
double WorstTarget(const TrackingAccuracy& acc) {
  double worst = 0;
  for (const SegmentAccuracy& a : acc.segments)
    if (a.label == "torso" || a.label.find("arm") != std::string::npos || a.label.find("thigh") != std::string::npos ||
        a.label.find("shin") != std::string::npos)
      worst = std::max(worst, a.direction_rmse_deg);
  return worst;
}

// The templates' joint centres against the scan's true ones (the scan pose, world), per joint: the
// template's own error, before any tracking.
void PrintTemplateErrors(const std::vector<std::string>& names, const std::vector<const KinematicModel*>& models,
                         const std::map<std::string, Eigen::Vector3d>& truth) {
  if (models.empty() || truth.empty()) return;
  std::printf("\n### the templates' joint centres against the scan's truth (cm)\n\n| joint |");
  for (const std::string& n : names) std::printf(" %s |", n.c_str());
  std::printf("\n|---|");
  for (std::size_t k = 0; k < names.size(); ++k) std::printf("---|");
  std::printf("\n");
  std::vector<double> sum(models.size(), 0), worst(models.size(), 0);
  int rows = 0;
  for (int j = 0; j < models[0]->JointCount(); ++j) {
    const auto it = truth.find(models[0]->name(j));
    if (it == truth.end()) continue;
    std::printf("| %s |", it->first.c_str());
    for (std::size_t k = 0; k < models.size(); ++k) {
      const int i = models[k]->Find(it->first);
      const double cm = i < 0 ? -1.0 : 100 * (models[k]->joint(i).origin - it->second).norm();
      std::printf(" %.2f |", cm);
      sum[k] += cm;
      worst[k] = std::max(worst[k], cm);
    }
    std::printf("\n");
    ++rows;
  }
  std::printf("| mean / worst |");
  for (std::size_t k = 0; k < models.size(); ++k) std::printf(" %.2f / %.2f |", sum[k] / std::max(1, rows), worst[k]);
  std::printf("\n");
}

void PrintTable(const std::string& motion, const std::vector<Run>& runs) {
  std::printf("\n### %s\n\n| segment |", motion.c_str());
  for (const Run& r : runs) std::printf(" %s |", r.method.c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < runs.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (std::size_t s = 0; s < runs[0].acc.segments.size(); ++s) {
    std::printf("| %s (direction RMSE, deg) |", runs[0].acc.segments[s].label.c_str());
    for (const Run& r : runs) std::printf(" %.2f |", r.acc.segments[s].direction_rmse_deg);
    std::printf("\n");
  }
  if (g_joints)
    for (std::size_t j = 0; j < runs[0].acc.joints.size(); ++j) {
      std::printf("| %s (joint centre, mean cm) |", runs[0].acc.joints[j].name.c_str());
      for (const Run& r : runs) std::printf(" %.2f |", j < r.acc.joints.size() ? r.acc.joints[j].mean_cm : -1.0);
      std::printf("\n");
    }
  std::printf("| joint centres (mean, cm) |");
  for (const Run& r : runs) std::printf(" %.2f |", r.acc.joint_centre_mean_cm);
  std::printf("\n| frames ok / poor / failed |");
  for (const Run& r : runs) std::printf(" %d / %d / %d |", r.ok, r.poor, r.failed);
  std::printf("\n| worst of torso, arms, thighs, shins over ok frames (RMSE, deg) |");
  for (const Run& r : runs) std::printf(" %.2f |", WorstTarget(r.acc_ok));
  std::printf("\n| joint centres over ok frames (mean, cm) |");
  for (const Run& r : runs) std::printf(" %.2f |", r.acc_ok.joint_centre_mean_cm);
  std::printf("\n| frames whose hull the capture volume cut off (carve: touches_boundary) |");
  for (const Run& r : runs) std::printf(" %d |", r.at_boundary);
  std::printf("\n| inside the volume: frames ok / poor / failed |");
  for (const Run& r : runs) std::printf(" %d / %d / %d |", r.inside_ok_count, r.inside_poor, r.inside_failed);
  std::printf("\n| inside the volume: worst of torso, arms, thighs, shins over ok frames (RMSE, deg) |");
  for (const Run& r : runs) std::printf(" %.2f |", WorstTarget(r.inside_ok));
  std::printf("\n| inside the volume: joint centres over ok frames (mean, cm) |");
  for (const Run& r : runs) std::printf(" %.2f |", r.inside_ok.joint_centre_mean_cm);
  std::printf("\n| time per frame (ms, wall, frames in parallel) |");
  for (const Run& r : runs) std::printf(" %.1f |", r.ms_per_frame);
  std::printf("\n");
}

// One row of the summary over sessions: the target segments (left and right the worse of the two),
// the joint centres, the frames' status and the time.
struct SummaryRow {
  std::string session, method;
  Run run;
};

double Rmse(const TrackingAccuracy& a, const std::string& label) {
  for (const SegmentAccuracy& s : a.segments)
    if (s.label == label) return s.direction_rmse_deg;
  return -1;
}

void PrintSummary(const std::vector<SummaryRow>& rows) {
  std::printf("\n### summary over sessions (direction RMSE, deg: left/right the worse; joint centres mean cm)\n\n");
  std::printf("| session | method | torso | upper arms | forearms | thighs | shins | worst | joints (cm) | ok / poor / failed | ms per frame | cut off by the volume | inside: ok / poor / failed | inside: worst over ok (deg) | inside: joints over ok (cm) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const SummaryRow& r : rows) {
    const TrackingAccuracy& a = r.run.acc;
    const double torso = Rmse(a, "torso");
    const double arm = std::max(Rmse(a, "left upper arm"), Rmse(a, "right upper arm"));
    const double fore = std::max(Rmse(a, "left forearm"), Rmse(a, "right forearm"));
    const double thigh = std::max(Rmse(a, "left thigh"), Rmse(a, "right thigh"));
    const double shin = std::max(Rmse(a, "left shin"), Rmse(a, "right shin"));
    const double worst = std::max({torso, arm, fore, thigh, shin});
    std::printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %d / %d / %d | %.1f | %d | %d / %d / %d | %.2f | %.2f |\n",
                r.session.c_str(), r.method.c_str(), torso, arm, fore, thigh, shin, worst, a.joint_centre_mean_cm,
                r.run.ok, r.run.poor, r.run.failed, r.run.ms_per_frame, r.run.at_boundary, r.run.inside_ok_count,
                r.run.inside_poor, r.run.inside_failed, WorstTarget(r.run.inside_ok), r.run.inside_ok.joint_centre_mean_cm);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Tracking accuracy of the hierarchical ICP on simulated sessions"};
  std::string scan;
  std::vector<std::string> template_paths;
  int scan_frame = 1, threads = 2;
  bool paper = false, pcl = false, track = false, skip_gt = false, oracle = false, hinge_across = false;
  std::vector<std::string> sessions, sets;
  std::string frames;
  app.add_option("--frames", frames, "Only frames A-B (or one frame A)");
  app.add_option("--set", sets, "Frame fit option NAME=VALUE (repeatable; e.g. claim_distance=0.03, refine.iterations=0)")
      ->allow_extra_args(false);
  app.add_option("--scan", scan, "Scan session (simulated) for the ground-truth template")->required();
  app.add_option("--scan-frame", scan_frame, "Frame of the scan session")->capture_default_str();
  app.add_option("--template", template_paths,
                 "Also track with this template file, [NAME=]PATH (repeatable: each is a column, named NAME or by its session folder)")
      ->allow_extra_args(false);
  app.add_option("--threads", threads, "Worker threads")->capture_default_str();
  app.add_flag("--paper", paper, "Also the hierarchy alone (no articulated refinement)");
  app.add_flag("--pcl", pcl, "Also the PCL per-segment rigid ICP baseline");
  app.add_flag("--track", track, "Also tracking mode (each frame from the previous frame's pose; one thread)");
  app.add_flag("--hinge-axes-across-bend", hinge_across,
               "The --template's elbows and knees get their hinge axis across the scan's bend (as the ground truth's)");
  app.add_flag("--joints", g_joints, "One row per joint centre in the tables");
  app.add_flag("--per-frame", g_per_frame, "Print the frames that are not ok or are off by more than 10 degrees");
  app.add_flag("--from-truth", oracle,
               "Also every frame started from its true pose (a search that missed, or a score that misled?)");
  app.add_flag("--skip-gt", skip_gt, "Only the --template run (needs --template)");
  app.add_option("sessions", sessions, "Performance sessions (simulated, carved)")->required();
  CLI11_PARSE(app, argc, argv);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  if (!frames.empty()) {
    const std::size_t dash = frames.find('-');
    g_first = std::stoi(frames.substr(0, dash));
    g_last = dash == std::string::npos ? g_first : std::stoi(frames.substr(dash + 1));
  }
  FrameFitOptions o;
  {
    std::map<std::string, double*> d = {
        {"claim_distance", &o.claim_distance}, {"claim_normal_dot", &o.claim_normal_dot},
        {"coarse_accept_ratio", &o.coarse_accept_ratio}, {"coarse_gate", &o.coarse_gate},
        {"accept_segment_ratio", &o.accept_segment_ratio},
        {"segment_retry_ratio", &o.segment_retry_ratio}, {"segment_poor_ratio", &o.segment_poor_ratio},
        {"data_spacing", &o.data_spacing}, {"inlier_distance", &o.inlier_distance},
        {"segment.normal_min_dot", &o.segment.normal_min_dot}, {"segment.end_distance", &o.segment.end_distance},
        {"segment.start_distance", &o.segment.start_distance}, {"segment.shrink", &o.segment.shrink},
        {"root.start_distance", &o.root.start_distance}, {"root_refit_start_distance", &o.root_refit_start_distance}, {"root.end_distance", &o.root.end_distance},
        {"segment.trim_fraction", &o.segment.trim_fraction}, {"refine.gate", &o.refine.gate},
        {"refine.label_distance", &o.refine.label_distance}, {"refine.converged_angle", &o.refine.converged_angle},
        {"refine.converged_shift", &o.refine.converged_shift}, {"refine.robust_scale", &o.refine.robust_scale}};
    std::map<std::string, int*> n = {
        {"root_yaw_candidates", &o.root_yaw_candidates}, {"root_ranking_iterations", &o.root_ranking_iterations},
        {"root_trunk_segments", &o.root_trunk_segments}, {"root_hypotheses", &o.root_hypotheses},
        {"coarse_starts", &o.coarse_starts}, {"coarse_directions", &o.coarse_directions},
        {"limb_recovery_starts", &o.limb_recovery_starts}, {"recovery.other_solved", &o.recovery.other_solved},
        {"recovery.wide_solved", &o.recovery.wide_solved}, {"recovery.wide_bases", &o.recovery.wide_bases},
        {"segment.max_iterations", &o.segment.max_iterations}, {"segment.max_samples", &o.segment.max_samples},
        {"segment.max_data_points", &o.segment.max_data_points}, {"root.max_iterations", &o.root.max_iterations},
        {"refine.iterations", &o.refine.iterations}, {"refine.max_samples", &o.refine.max_samples},
        {"refine.max_data_points", &o.refine.max_data_points}, {"refine.coarse_iterations", &o.refine.coarse_iterations},
        {"refine.coarse_data_points", &o.refine.coarse_data_points}, {"refine.label_every", &o.refine.label_every}};
    std::map<std::string, bool*> b = {{"recover", &o.recover}, {"limb_recovery_only", &o.limb_recovery_only},
                                      {"start_pose_first", &o.start_pose_first},
                                      {"segment.data_to_model", &o.segment.data_to_model}};
    for (const std::string& kv : sets) {
      const std::size_t eq = kv.find('=');
      const std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
      if (d.count(key)) *d[key] = std::stod(value);
      else if (n.count(key)) *n[key] = std::stoi(value);
      else if (b.count(key)) *b[key] = value == "1" || value == "true";
      else {
        std::fprintf(stderr, "icp_accuracy: --set: unknown option '%s'\n", key.c_str());
        return 2;
      }
    }
    const std::string problem = o.Check();
    if (!problem.empty()) {
      std::fprintf(stderr, "icp_accuracy: --set: %s\n", problem.c_str());
      return 2;
    }
  }

  try {
    // Ground-truth template from the scan session.
    const sim::Performer performer(bench::PerformerFromTruth((fs::path(scan) / "ground_truth" / "truth.json").string()));
    const nlohmann::json truth_json = nlohmann::json::parse(ReadFile((fs::path(scan) / "ground_truth" / "truth.json").string()));
    const sim::Motion scan_motion = sim::ParseMotion(truth_json.at("motion").get<std::string>());
    const sim::SimPose scan_pose =
        scan_motion == sim::Motion::kScanPose
            ? sim::ScanPoseWith(performer, bench::ScanPoseFromTruth((fs::path(scan) / "ground_truth" / "truth.json").string()))
            : sim::MotionPose(scan_motion, performer, scan_frame, truth_json.at("fps").get<double>());
    std::vector<Eigen::Vector3f> sp, sn;
    std::string file, why;
    if (!LoadHullSurface((fs::path(scan) / "hulls").string(), scan_frame, &sp, &sn, &file, &why))
      throw InputError(why);
    const BodyTemplate gt = bench::GroundTruthTemplate(performer, scan_pose, sp, sn, scan);
    const IcpModel gt_model = IcpModel::Prepare(gt);
    std::printf("ground-truth template from %s (%d surface points of the %s)\n", scan.c_str(), gt.surface.size(),
                file.c_str());
    // The templates to compare (e.g. from the scan alone and refined by a range-of-motion trial):
    // one is "builder template"; several are named by the session folder they were built in.
    std::vector<std::unique_ptr<IcpModel>> builts;
    std::vector<std::string> built_names;
    for (const std::string& arg : template_paths) {
      // NAME=PATH names the column; a bare path is "builder template" alone, else its session folder's.
      const std::size_t eq = arg.find('=');
      const std::string path = eq == std::string::npos ? arg : arg.substr(eq + 1);
      BodyTemplate body = LoadTemplate(path);
      if (hinge_across) body.model = bench::HingeAxesAcrossTheBend(body.model);
      builts.push_back(std::make_unique<IcpModel>(IcpModel::Prepare(body)));
      const std::string folder = fs::absolute(path).parent_path().parent_path().filename().string();
      built_names.push_back(eq != std::string::npos     ? arg.substr(0, eq) + " template"
                            : template_paths.size() == 1 ? "builder template"
                                                         : "template of " + folder);
    }
    const IcpModel* built = builts.empty() ? nullptr : builts.front().get();
    {
      const TruthJoints scan_truth = LoadTruthJoints((fs::path(scan) / "ground_truth" / "joints.csv").string());
      std::vector<const KinematicModel*> models;
      for (const auto& b : builts) models.push_back(&b->kinematics());
      if (scan_truth.count(scan_frame)) PrintTemplateErrors(built_names, models, scan_truth.at(scan_frame));
    }

    std::map<std::string, std::vector<double>> required;  // segment label -> per-motion RMSE (GT template)
    std::vector<SummaryRow> summary;
    for (const std::string& session : sessions) {
      const Frames f = LoadFrames(session);
      g_frames = &f;
      const TruthJoints truth = LoadTruthJoints((fs::path(session) / "ground_truth" / "joints.csv").string());
      std::vector<Run> runs;
      if (!skip_gt || !built) runs.push_back(TrackAll("hierarchical ICP, GT template", gt_model, f, o, truth));
      if (paper) {
        FrameFitOptions p = o;
        p.refine.iterations = 0;
        runs.push_back(TrackAll("hierarchy only (paper), GT template", gt_model, f, p, truth));
      }
      if (track && (!skip_gt || !built))
        runs.push_back(TrackSequential("tracking mode (from previous), GT template", gt_model, f, o, truth));
      if (track && built)
        runs.push_back(TrackSequential("tracking mode (from previous), builder template", *built, f, o, truth));
      for (std::size_t k = 0; k < builts.size(); ++k)
        runs.push_back(TrackAll("hierarchical ICP, " + built_names[k], *builts[k], f, o, truth));
      if (oracle && (!skip_gt || !built))
        runs.push_back(TrackAll("started at the true pose, GT template", gt_model, f, o, truth, true));
      if (oracle && built) {
        runs.push_back(TrackAll("started at the true pose, builder template", *built, f, o, truth, true));
        // The start itself: how near the template's skeleton can come to the true joints.
        std::vector<TrackedFrame> as_is(f.index.size());
        for (std::size_t i = 0; i < f.index.size(); ++i) {
          as_is[i].frame = f.index[i];
          const auto it = truth.find(f.index[i]);
          if (it == truth.end()) continue;
          as_is[i].fit.status = FitStatus::kOk;
          as_is[i].fit.pose = bench::PoseFromTruthJoints(built->kinematics(), it->second);
          as_is[i].fit.world_from_joint = ForwardKinematics(built->kinematics(), as_is[i].fit.pose);
        }
        runs.push_back(Summarise("the true pose (no fit), builder template", *built, as_is,
                                 std::chrono::steady_clock::now(), truth));
      }
      if (pcl) {
        // Start: the neutral template on the data's centroid (as the hierarchy's root starts), and on the
        // hierarchy's own root fit.
        const KinematicModel& km = gt_model.kinematics();
        std::vector<Eigen::Isometry3d> at_centroid(f.index.size()), on_root(f.index.size());
        tbb::parallel_for(0, int(f.index.size()), [&](int i) {
          Eigen::Vector3d c = Eigen::Vector3d::Zero();
          for (const Eigen::Vector3f& p : f.points[i]) c += p.cast<double>();
          c /= double(std::max<std::size_t>(1, f.points[i].size()));
          at_centroid[i] = Eigen::Translation3d(c - gt_model.neutral_centroid()) * Eigen::Isometry3d::Identity();
          const FrameFit fit = FitFrame(gt_model, f.points[i], f.normals[i], o);
          on_root[i] = fit.world_from_joint[0] * km.world_from_fixed_neutral(0).inverse(Eigen::Isometry);
        });
        runs.push_back(PclAll("PCL rigid ICP per segment, from the centroid", gt_model, f, truth, at_centroid));
        runs.push_back(PclAll("PCL rigid ICP per segment, from our root", gt_model, f, truth, on_root));
      }
      const std::string motion = fs::path(session).filename().string();
      PrintTable(motion + " (" + std::to_string(f.index.size()) + " frames)", runs);
      for (const SegmentAccuracy& s : runs[0].acc.segments) required[s.label].push_back(s.direction_rmse_deg);
      for (const Run& r : runs) summary.push_back({motion, r.method, r});
      std::fflush(stdout);
    }
    std::printf("\n### summary: direction RMSE per motion, hierarchical ICP with the ground-truth template\n\n");
    for (const auto& kv : required) {
      std::printf("%-18s", kv.first.c_str());
      for (double v : kv.second) std::printf(" %6.2f", v);
      std::printf("\n");
    }
    PrintSummary(summary);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "icp_accuracy: %s\n", e.what());
    return 1;
  }
  return 0;
}
