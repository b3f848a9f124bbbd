#include "sim/boards/calibration_session.h"

#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "session/session.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>

namespace hullcap::sim {

std::string CalibrationSessionOptions::Check() const {
  if (out_dir.empty()) return "out_dir must name the session folder to create";
  if (rig.cameras.empty()) return "rig has no cameras";
  if (const std::string e = board.Check(); !e.empty()) return "board: " + e;
  if (const std::string e = placements.Check(); !e.empty()) return "placements: " + e;
  if (const std::string e = render.Check(); !e.empty()) return "render: " + e;
  if (image_format != "png" && image_format != "jpg") return "image_format must be \"png\" or \"jpg\"";
  if (!(nominal_position_sigma >= 0 && nominal_rotation_sigma_deg >= 0 && nominal_focal_sigma >= 0 &&
        nominal_focal_sigma < 0.3))
    return "nominal perturbations must not be negative (and the focal one below 0.3)";
  return {};
}

std::string CalibrationSessionResult::Summary() const {
  std::ostringstream ss;
  ss << "calibration session " << session_dir << ": " << frames << " board placements, " << views_with_board
     << " camera views with the board, " << seconds << " s";
  return ss.str();
}

Rig NominalRig(const Rig& truth, const CalibrationSessionOptions& o) {
  Rig rig = truth;
  std::mt19937_64 rng(o.seed ^ 0x5EEDull);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double kDeg = 3.14159265358979323846 / 180.0;
  for (Camera& cam : rig.cameras) {
    const Eigen::Vector3d C = cam.Centre() + o.nominal_position_sigma * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d axis_angle = o.nominal_rotation_sigma_deg * kDeg * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    Eigen::Matrix3d dR = Eigen::Matrix3d::Identity();
    if (axis_angle.norm() > 0) dR = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
    cam.cam_from_world_R = dR * cam.cam_from_world_R;
    cam.cam_from_world_t = -cam.cam_from_world_R * C;
    const double f = cam.fx() * (1.0 + o.nominal_focal_sigma * normal(rng));
    cam.K << f, 0, 0.5 * (cam.width - 1), 0, f, 0.5 * (cam.height - 1), 0, 0, 1;
    cam.dist = {0, 0, 0, 0, 0};
  }
  return rig;
}

CalibrationSessionResult SimulateCalibrationSession(const CalibrationSessionOptions& o,
                                                    const std::function<void(int, int)>& progress) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("calibration session options: " + err);
  ValidateRig(o.rig, "calibration session rig");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<BoardPlacement> placements = MakeBoardPlacements(o.rig, o.board, o.placements);
  const BoardRenderer renderer(o.board, o.render);

  SessionInfo info;
  info.kind = SessionKind::kCalibration;
  info.frame_count = int(placements.size());
  info.image_format = o.image_format;
  info.fps = 1.0;  // one board placement per frame, not a video rate
  nlohmann::ordered_json extra;
  extra["calibration_board"] = nlohmann::ordered_json::parse(o.board.ToJson());
  std::vector<int> floor_frames;
  for (std::size_t i = 0; i < placements.size(); ++i)
    if (placements[i].on_floor) floor_frames.push_back(int(i));
  if (!floor_frames.empty()) {
    extra["floor_frame"] = floor_frames[0];
    extra["floor_frames"] = floor_frames;
  }
  extra["simulated"] = true;
  info.extra_json = extra.dump();

  SessionWriter writer(o.out_dir, info, NominalRig(o.rig, o));
  writer.WriteExtraFile("ground_truth/rig.json", RigToJson(o.rig));

  std::vector<cv::Mat> backgrounds(o.rig.cameras.size());
  for (int c = 0; c < o.rig.CameraCount(); ++c) {
    if (o.background) backgrounds[c] = o.background(c);
    if (backgrounds[c].empty()) backgrounds[c] = PlainBackdrop(o.rig.cameras[c]);
  }
  CalibrationSessionResult result;
  result.session_dir = o.out_dir;
  std::ostringstream poses;
  poses.precision(12);
  poses << "frame,on_floor,qw,qx,qy,qz,tx,ty,tz\n";
  for (std::size_t f = 0; f < placements.size(); ++f) {
    const Eigen::Isometry3d& T = placements[f].world_from_board;
    const Eigen::Quaterniond q(T.linear());
    poses << f << "," << (placements[f].on_floor ? 1 : 0) << "," << q.w() << "," << q.x() << "," << q.y() << ","
          << q.z() << "," << T.translation().x() << "," << T.translation().y() << "," << T.translation().z() << "\n";
    for (int c = 0; c < o.rig.CameraCount(); ++c) {
      BoardRenderStats stats;
      const std::uint64_t seed = o.seed * 1000003ull + f * 131ull + c;
      const cv::Mat image = renderer.Render(o.rig.cameras[c], T, backgrounds[c], seed, &stats);
      if (stats.front_visible) ++result.views_with_board;
      writer.WriteFrame(c, int(f), image);
    }
    ++result.frames;
    if (progress) progress(int(f) + 1, int(placements.size()));
  }
  writer.WriteExtraFile("ground_truth/board_poses.csv", poses.str());
  writer.Finish();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace hullcap::sim
