#include "sim/boards/board_placements.h"

#include "common/input_error.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace hullcap::sim {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
}

std::string BoardPlacementOptions::Check() const {
  if (held_count < 0) return "held_count must not be negative";
  if (extra_floor_boards < 0) return "extra_floor_boards must not be negative";
  if (!(floor_spread >= 0)) return "floor_spread must not be negative";
  if (!(max_centre_height >= min_centre_height)) return "max_centre_height must be at least min_centre_height";
  if (!(reach >= 0)) return "reach must not be negative";
  if (!(max_turn_deg >= 0 && max_turn_deg <= 180)) return "max_turn_deg must be in [0, 180]";
  if (!(max_elevation_deg >= min_elevation_deg && max_elevation_deg < 90 && min_elevation_deg > -90))
    return "elevation range must satisfy -90 < min_elevation_deg <= max_elevation_deg < 90";
  if (!(max_roll_deg >= 0 && max_extra_tilt_deg >= 0 && max_extra_tilt_deg < 80))
    return "max_roll_deg must not be negative and max_extra_tilt_deg must be in [0, 80)";
  return {};
}

Eigen::Isometry3d FloorBoardPose(const CharucoBoardSpec& spec) {
  Eigen::Isometry3d world_from_board = Eigen::Isometry3d::Identity();
  world_from_board.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  world_from_board.translation() = -(world_from_board.linear() * spec.Centre());
  return world_from_board;
}

std::vector<BoardPlacement> MakeBoardPlacements(const Rig& rig, const CharucoBoardSpec& spec,
                                                const BoardPlacementOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("board placement options: " + err);
  std::vector<BoardPlacement> out;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double a, double b) { return a + (b - a) * unit(rng); };
  if (o.floor_board) {
    out.push_back({FloorBoardPose(spec), true});
    for (int i = 0; i < o.extra_floor_boards; ++i) {
      Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
      move.linear() = Eigen::AngleAxisd(uniform(-180.0, 180.0) * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      move.translation() = Eigen::Vector3d(uniform(-o.floor_spread, o.floor_spread), uniform(-o.floor_spread, o.floor_spread), 0);
      out.push_back({move * FloorBoardPose(spec), true});
    }
  }
  const CaptureVolume& vol = rig.capture_volume;
  for (int i = 0; i < o.held_count; ++i) {
    const Eigen::Vector3d centre(uniform(vol.min.x() - o.reach, vol.max.x() + o.reach),
                                 uniform(vol.min.y() - o.reach, vol.max.y() + o.reach),
                                 uniform(o.min_centre_height, o.max_centre_height));
    // The operator turns the printed face towards one camera (chosen in turn, so every camera gets its
    // share), give or take a random turn; neighbouring cameras see it too.
    Eigen::Vector3d face = Eigen::Vector3d::UnitZ();
    if (!rig.cameras.empty()) {
      const Camera& target = rig.cameras[(i + int(o.seed)) % rig.cameras.size()];
      face = (target.Centre() - centre).normalized();
    }
    const double az0 = std::atan2(face.y(), face.x());
    const double el0 = std::asin(std::clamp(face.z(), -1.0, 1.0));
    const double az = az0 + uniform(-o.max_turn_deg, o.max_turn_deg) * kDeg;
    const double el = std::clamp(el0 + uniform(-o.max_turn_deg, o.max_turn_deg) * 0.5 * kDeg,
                                 o.min_elevation_deg * kDeg, o.max_elevation_deg * kDeg);
    face = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Eigen::Vector3d z = -face;
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d R;
    R.col(0) = x, R.col(1) = y, R.col(2) = z;
    const Eigen::Matrix3d tilt =
        (Eigen::AngleAxisd(uniform(-o.max_extra_tilt_deg, o.max_extra_tilt_deg) * kDeg, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(uniform(-o.max_extra_tilt_deg, o.max_extra_tilt_deg) * kDeg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(uniform(-o.max_roll_deg, o.max_roll_deg) * kDeg, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    BoardPlacement p;
    p.world_from_board.linear() = R * tilt;
    // Place the chessboard centre (not the board origin) at `centre`.
    p.world_from_board.translation() = centre - p.world_from_board.linear() * spec.Centre();
    out.push_back(p);
  }
  return out;
}

}  // namespace hullcap::sim
