#include "rigs/calibration/rig_calibration.h"

#include "rigs/calibration/pose_graph.h"
#include "common/input_error.h"
#include "rigs/rig_io.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

namespace hullcap {

std::string RigCalibrationOptions::Check() const {
  if (const std::string e = detection.Check(); !e.empty()) return "detection: " + e;
  if (const std::string e = intrinsics.Check(); !e.empty()) return "intrinsics: " + e;
  if (const std::string e = bundle.Check(); !e.empty()) return "bundle: " + e;
  if (!(max_view_angle_deg > 0 && max_view_angle_deg <= 90)) return "max_view_angle_deg must be in (0, 90]";
  if (!(max_view_pnp_rms_px > 0)) return "max_view_pnp_rms_px must be positive";
  if (coverage_grid < 1 || coverage_grid > 64) return "coverage_grid must be in 1..64";
  return {};
}

const char* ToString(RigCalibrationStatus s) {
  switch (s) {
    case RigCalibrationStatus::kOk: return "ok";
    case RigCalibrationStatus::kNoFloorBoard: return "no_floor_board";
    case RigCalibrationStatus::kCameraWithoutBoard: return "camera_without_board";
    case RigCalibrationStatus::kDisconnected: return "disconnected";
    case RigCalibrationStatus::kFailed: return "failed";
  }
  return "failed";
}

std::string RigCalibrationResult::Summary() const {
  std::ostringstream ss;
  if (status == RigCalibrationStatus::kOk) {
    double worst = 0;
    std::string worst_name;
    for (const auto& c : cameras)
      if (c.rms_px >= worst) worst = c.rms_px, worst_name = c.name;
    ss.precision(3);
    ss << "calibrated " << cameras.size() << " cameras from " << frames_used << " of " << frames
       << " board placements: RMS " << rms_px << " px (worst " << worst_name << " " << worst << " px), " << outliers
       << " outlier corners dropped";
  } else {
    ss << "calibration failed (" << ToString(status) << "): " << message;
  }
  return ss.str();
}

namespace {

std::string JoinNames(const Rig& rig, const std::vector<int>& cams) {
  std::string s;
  for (std::size_t i = 0; i < cams.size(); ++i) s += (i ? ", " : "") + rig.cameras[cams[i]].name;
  return s;
}

// The pair of cameras from two groups whose optical axes are closest in direction: holding the board
// between them (facing both) joins the groups.
std::pair<int, int> ClosestPair(const Rig& rig, const std::vector<int>& a, const std::vector<int>& b) {
  std::pair<int, int> best{a[0], b[0]};
  double best_cos = -2;
  for (int i : a)
    for (int j : b) {
      const double c = rig.cameras[i].cam_from_world_R.row(2).dot(rig.cameras[j].cam_from_world_R.row(2));
      if (c > best_cos) best_cos = c, best = {i, j};
    }
  return best;
}

}  // namespace

RigCalibrationResult CalibrateRig(const Rig& nominal, const CalibrationBoard& board, const BoardObservations& obs,
                                  const FloorFrames& floor, const RigCalibrationOptions& o,
                                  const std::function<void(const std::string&)>& progress) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("calibration options: " + err);
  if (const std::string err = board.Check(); !err.empty()) throw InputError("calibration board: " + err);
  const auto start = std::chrono::steady_clock::now();
  const int C = nominal.CameraCount(), F = obs.FrameCount();
  const int floor_frame = floor.origin;
  std::vector<bool> is_floor(F, false);
  for (int f : floor.others)
    if (f >= 0 && f < F) is_floor[f] = true;
  if (floor_frame >= 0 && floor_frame < F) is_floor[floor_frame] = true;
  if (obs.CameraCount() != C)
    throw InputError("calibration: observations are for " + std::to_string(obs.CameraCount()) +
                     " cameras but the rig has " + std::to_string(C));
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  RigCalibrationResult result;
  result.frames = F;
  result.floor_frame = floor_frame;
  result.issues = obs.issues;
  result.cameras.resize(C);
  for (int c = 0; c < C; ++c) {
    result.cameras[c].name = nominal.cameras[c].name;
    result.cameras[c].views_detected = obs.ViewCount(c);
  }

  // 2. Intrinsics per camera (independent: parallel).
  say("intrinsics: calibrating " + std::to_string(C) + " cameras from their own views");
  std::vector<IntrinsicsResult> intr(C);
  tbb::parallel_for(0, C, [&](int c) {
    std::vector<IntrinsicsView> views;
    for (int f = 0; f < F; ++f)
      if (obs.views[c][f].size() > 0) views.push_back({f, &obs.views[c][f]});
    intr[c] = CalibrateIntrinsics(board, views, nominal.cameras[c].width, nominal.cameras[c].height, o.intrinsics);
  });
  for (int c = 0; c < C; ++c) {
    CameraCalibrationReport& rep = result.cameras[c];
    if (intr[c].ok) {
      rep.intrinsics_rms_px = intr[c].rms_px;
      rep.views_rejected = int(intr[c].rejected_frames.size());
    } else if (rep.views_detected > 0) {
      // Too few views for its own calibration: start from the nominal lens; the adjustment refines it.
      intr[c].K = nominal.cameras[c].K;
      intr[c].dist = nominal.cameras[c].dist;
      rep.note = "intrinsics started from the session rig (" + intr[c].message + ")";
      result.issues.push_back(rep.name + ": " + rep.note);
    }
    say("  " + rep.name + ": " + std::to_string(rep.views_detected) + " views, " +
        (intr[c].ok ? "RMS " + std::to_string(intr[c].rms_px) + " px" : "no own calibration"));
  }

  // 3. Single-view poses and the pose graph.
  std::vector<ViewPose> views;
  std::vector<std::vector<bool>> view_used(C, std::vector<bool>(F, false));
  for (int c = 0; c < C; ++c) {
    for (int f = 0; f < F; ++f) {
      const BoardDetection& d = obs.views[c][f];
      if (d.size() == 0) continue;
      ViewPose vp;
      vp.camera = c;
      vp.frame = f;
      if (!SolveViewPose(board, d, intr[c].K, intr[c].dist, &vp)) continue;
      if (vp.view_angle_deg > o.max_view_angle_deg || vp.rms_px > o.max_view_pnp_rms_px) {
        ++result.cameras[c].views_rejected;
        continue;
      }
      views.push_back(vp);
      view_used[c][f] = true;
    }
  }
  for (const ViewPose& v : views)
    if (is_floor[v.frame]) result.cameras[v.camera].sees_floor_board = true;
  say("pose graph: " + std::to_string(views.size()) + " usable views");
  Eigen::Isometry3d world_from_floor = FloorWorldFromBoard(board);
  const PoseGraphResult graph = InitialPoses(C, F, views, floor_frame, world_from_floor);

  // Failures an operator can fix by filming more.
  std::vector<int> blind;
  for (int c = 0; c < C; ++c) {
    bool any = false;
    for (int f = 0; f < F; ++f) any = any || view_used[c][f];
    if (!any) blind.push_back(c);
  }
  std::vector<std::vector<int>> seeing_groups;  // groups of cameras that have views
  int floor_group = -1;
  for (std::size_t g = 0; g < graph.camera_groups.size(); ++g) {
    const auto& grp = graph.camera_groups[g];
    if (grp.size() == 1 && std::find(blind.begin(), blind.end(), grp[0]) != blind.end()) continue;
    if (int(g) == graph.floor_group) floor_group = int(seeing_groups.size());
    seeing_groups.push_back(grp);
  }
  for (const auto& g : seeing_groups) {
    std::vector<std::string> names;
    for (int c : g) names.push_back(nominal.cameras[c].name);
    result.camera_groups.push_back(names);
  }
  std::ostringstream msg;
  if (floor_frame < 0 || floor_frame >= F) {
    result.status = RigCalibrationStatus::kNoFloorBoard;
    msg << "the floor frame " << floor_frame << " is not a frame of the session; name the frame in which the board "
        << "lies on the floor (session.json \"floor_frame\" or --floor-frame)";
  } else if (floor_group < 0) {
    result.status = RigCalibrationStatus::kNoFloorBoard;
    msg << "no camera found the board in floor frame " << floor_frame + obs.first_frame
        << ", so the world frame is undefined; film the board lying flat on the floor in the middle of the "
        << "volume, printed side up, where the upper cameras see it";
  } else if (!blind.empty()) {
    result.status = RigCalibrationStatus::kCameraWithoutBoard;
    msg << "camera(s) " << JoinNames(nominal, blind) << " never saw the board well enough to use ("
        << "views with the board found:";
    for (int c : blind) msg << " " << nominal.cameras[c].name << "=" << result.cameras[c].views_detected;
    msg << "); film the board held facing each of them, filling a good part of their image, not edge-on";
  } else if (seeing_groups.size() > 1) {
    result.status = RigCalibrationStatus::kDisconnected;
    msg << "the cameras fall apart into " << seeing_groups.size() << " groups that never saw the board at the same "
        << "time:";
    for (std::size_t g = 0; g < seeing_groups.size(); ++g)
      msg << " {" << JoinNames(nominal, seeing_groups[g]) << "}" << (int(g) == floor_group ? " (sees the floor board)" : "");
    msg << ". To join them, film the board held between";
    const auto& main_group = seeing_groups[floor_group];
    for (std::size_t g = 0; g < seeing_groups.size(); ++g) {
      if (int(g) == floor_group) continue;
      const auto pair = ClosestPair(nominal, main_group, seeing_groups[g]);
      msg << " " << nominal.cameras[pair.first].name << " and " << nominal.cameras[pair.second].name << ";";
    }
    msg << " facing both cameras so that each finds it";
  }
  if (result.status != RigCalibrationStatus::kFailed || !msg.str().empty()) {
    result.message = msg.str();
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  // 4. Bundle adjustment.
  BundleProblem problem;
  problem.board = board;
  problem.cameras.resize(C);
  for (int c = 0; c < C; ++c) {
    problem.cameras[c].used = graph.cam_from_world[c].has_value();
    problem.cameras[c].K = intr[c].K;
    problem.cameras[c].dist = intr[c].dist;
    if (graph.cam_from_world[c]) problem.cameras[c].cam_from_world = *graph.cam_from_world[c];
  }
  problem.world_from_board = graph.world_from_board;
  problem.fixed_frame = floor_frame;
  problem.world_from_fixed_board = world_from_floor;
  for (int f : floor.others)
    if (f != floor_frame) problem.floor_frames.push_back(f);
  for (const ViewPose& v : views) {
    if (!graph.world_from_board[v.frame] || !graph.cam_from_world[v.camera]) continue;
    const BoardDetection& d = obs.views[v.camera][v.frame];
    for (int i = 0; i < d.size(); ++i) problem.observations.push_back({v.camera, v.frame, d.ids[i], d.corners[i]});
  }
  say("bundle adjustment: " + std::to_string(problem.observations.size()) + " corners, " + std::to_string(C) +
      " cameras");
  const BundleAdjustmentResult ba = BundleAdjust(problem, o.bundle);
  say(ba.summary);
  result.bundle_summary = ba.summary;
  result.rms_px = ba.final_rms_px;
  result.outliers = ba.outliers;

  // Per-camera figures over inlier corners.
  const int G = o.coverage_grid;
  std::vector<double> sum2(C, 0);
  std::vector<std::set<int>> frames_used(C);
  std::set<int> all_frames;
  for (int c = 0; c < C; ++c) result.cameras[c].coverage_cells.assign(G * G, 0);
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    if (!ba.inlier[i]) continue;
    const BundleObservation& ob = problem.observations[i];
    CameraCalibrationReport& rep = result.cameras[ob.camera];
    const double e = ba.residual_px[i].norm();
    sum2[ob.camera] += e * e;
    rep.max_error_px = std::max(rep.max_error_px, e);
    ++rep.corners_used;
    frames_used[ob.camera].insert(ob.frame);
    all_frames.insert(ob.frame);
    const Camera& cam = nominal.cameras[ob.camera];
    const int gx = std::clamp(int((ob.uv.x() + 0.5) * G / cam.width), 0, G - 1);
    const int gy = std::clamp(int((ob.uv.y() + 0.5) * G / cam.height), 0, G - 1);
    ++rep.coverage_cells[gy * G + gx];
  }
  result.frames_used = int(all_frames.size());
  for (int c = 0; c < C; ++c) {
    CameraCalibrationReport& rep = result.cameras[c];
    rep.views_used = int(frames_used[c].size());
    rep.rms_px = rep.corners_used ? std::sqrt(sum2[c] / rep.corners_used) : 0.0;
    int filled = 0;
    for (int n : rep.coverage_cells) filled += n > 0;
    rep.coverage = double(filled) / (G * G);
  }

  Rig rig = nominal;
  for (int c = 0; c < C; ++c) {
    Camera& cam = rig.cameras[c];
    const BundleCamera& bc = ba.cameras[c];
    cam.K = bc.K;
    cam.dist = bc.dist;
    cam.cam_from_world_R = bc.cam_from_world.linear();
    cam.cam_from_world_t = bc.cam_from_world.translation();
  }
  try {
    ValidateRig(rig, "calibrated rig");
  } catch (const InputError& e) {
    result.status = RigCalibrationStatus::kFailed;
    result.message = std::string("the adjusted rig is not valid: ") + e.what();
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
  result.rig = rig;
  result.status = RigCalibrationStatus::kOk;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

CalibrationBoard SessionCalibrationBoard(const Session& session) {
  const std::string source = session.dir() + "/session.json";
  nlohmann::json extra;
  try {
    extra = nlohmann::json::parse(session.info().extra_json);
  } catch (const std::exception&) {
    throw InputError(source + ": the extra fields are not valid JSON");
  }
  if (!extra.contains("calibration_board"))
    throw InputError(source + ": no field 'calibration_board' describing the ChArUco board of this calibration session");
  return ParseCalibrationBoard(extra["calibration_board"].dump(), source);
}

std::vector<int> SessionFloorFrames(const Session& session) {
  nlohmann::json extra = nlohmann::json::parse(session.info().extra_json, nullptr, false);
  std::vector<int> out;
  if (extra.is_discarded() || !extra.contains("floor_frames")) return out;
  try {
    extra["floor_frames"].get_to(out);
  } catch (const std::exception&) {
    throw InputError(session.dir() + "/session.json: field 'floor_frames' must be a list of frame indices");
  }
  return out;
}

int SessionFloorFrame(const Session& session) {
  nlohmann::json extra = nlohmann::json::parse(session.info().extra_json, nullptr, false);
  if (extra.is_discarded() || !extra.contains("floor_frame")) return -1;
  if (!extra["floor_frame"].is_number_integer())
    throw InputError(session.dir() + "/session.json: field 'floor_frame' must be an integer frame index");
  return extra["floor_frame"].get<int>();
}

RigCalibrationResult CalibrateSession(const Session& session, const RigCalibrationOptions& o,
                                      const std::function<void(const std::string&)>& progress) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("calibration options: " + err);
  if (session.info().kind != SessionKind::kCalibration && progress)
    progress("warning: session kind is '" + ToString(session.info().kind) + "', not 'calibration'");
  const CalibrationBoard board = SessionCalibrationBoard(session);
  const int floor_abs = o.floor_frame >= 0 ? o.floor_frame : SessionFloorFrame(session);
  if (floor_abs < 0)
    throw InputError(session.dir() + "/session.json has no 'floor_frame' (the frame with the board lying on the "
                     "floor) and none was given");
  const int total = session.rig().CameraCount() * session.info().frame_count;
  int last_percent = -1;
  const BoardObservations obs = DetectBoards(session, board, o.detection, [&](int done, int all) {
    const int percent = 100 * done / std::max(1, all);
    if (percent / 10 != last_percent / 10 && progress) progress("detecting the board: " + std::to_string(percent) + "% of " + std::to_string(total) + " images");
    last_percent = percent;
  });
  FloorFrames floor(floor_abs - session.first_frame());
  for (int f : o.other_floor_frames.empty() ? SessionFloorFrames(session) : o.other_floor_frames)
    if (f != floor_abs) floor.others.push_back(f - session.first_frame());
  return CalibrateRig(session.rig(), board, obs, floor, o, progress);
}

std::string CalibrationReportToJson(const RigCalibrationResult& r) {
  nlohmann::ordered_json j;
  j["format"] = "hullcap-calibration-report/1";
  j["status"] = ToString(r.status);
  j["message"] = r.message;
  j["summary"] = r.Summary();
  j["rms_px"] = r.rms_px;
  j["floor_frame"] = r.floor_frame;
  j["frames"] = r.frames;
  j["frames_used"] = r.frames_used;
  j["outlier_corners"] = r.outliers;
  j["bundle_adjustment"] = r.bundle_summary;
  j["seconds"] = r.seconds;
  nlohmann::ordered_json cams = nlohmann::ordered_json::array();
  for (const CameraCalibrationReport& c : r.cameras) {
    nlohmann::ordered_json jc;
    jc["name"] = c.name;
    jc["views_detected"] = c.views_detected;
    jc["views_used"] = c.views_used;
    jc["views_rejected"] = c.views_rejected;
    jc["corners_used"] = c.corners_used;
    jc["intrinsics_rms_px"] = c.intrinsics_rms_px;
    jc["rms_px"] = c.rms_px;
    jc["max_error_px"] = c.max_error_px;
    jc["coverage"] = c.coverage;
    const int G = int(std::lround(std::sqrt(double(c.coverage_cells.size()))));
    nlohmann::ordered_json grid = nlohmann::ordered_json::array();
    for (int y = 0; y < G; ++y) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int x = 0; x < G; ++x) row.push_back(c.coverage_cells[y * G + x]);
      grid.push_back(row);
    }
    jc["coverage_cells"] = grid;
    jc["sees_floor_board"] = c.sees_floor_board;
    if (!c.note.empty()) jc["note"] = c.note;
    cams.push_back(jc);
  }
  j["cameras"] = cams;
  j["camera_groups"] = r.camera_groups;
  j["issues"] = r.issues;
  return j.dump(1);
}

}  // namespace hullcap
