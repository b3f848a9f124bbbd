// Calibrates a whole camera rig from a calibration session (docs/calibration.md):
//   1. detect the ChArUco board in every image (board_observations.h);
//   2. intrinsics per camera from its own views, rejecting outlier views (intrinsics.h);
//   3. initial poses of cameras and board placements by chaining shared views from the floor board
//      (pose_graph.h);
//   4. global bundle adjustment of all intrinsics, distortions and poses (bundle_adjustment.h).
// World frame: the board lying on the floor (FloorWorldFromBoard): origin at its centre, Z up. No other
// alignment is applied.
#pragma once

#include "rigs/calibration/board_detection.h"
#include "rigs/calibration/board_observations.h"
#include "rigs/calibration/bundle_adjustment.h"
#include "rigs/calibration/calibration_board.h"
#include "rigs/calibration/intrinsics.h"
#include "rigs/rig.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap {

struct RigCalibrationOptions {
  BoardDetectionOptions detection;
  IntrinsicsOptions intrinsics;
  BundleAdjustmentOptions bundle;
  int floor_frame = -1;             // frame with the board on the floor; -1 = session.json "floor_frame"
  // Further frames with the board lying on the floor elsewhere (absolute indices); empty = session.json
  // "floor_frames" without floor_frame. Each keeps the world's floor plane at z = 0 and Z up.
  std::vector<int> other_floor_frames;
  double max_view_angle_deg = 70.0; // views more oblique than this are left out of the pose graph and adjustment
  double max_view_pnp_rms_px = 3.0; // views whose single-view pose does not fit this well are left out
  int coverage_grid = 8;            // coverage = fraction of a grid × grid partition of the image with corners
  std::string Check() const;
};

enum class RigCalibrationStatus {
  kOk,
  kNoFloorBoard,         // no camera found the board in the floor frame: the world frame is undefined
  kCameraWithoutBoard,   // some camera never saw the board (usable views)
  kDisconnected,         // cameras fall apart into groups that share no board placement
  kFailed,               // the adjustment did not produce a valid rig
};
const char* ToString(RigCalibrationStatus status);

struct CameraCalibrationReport {
  std::string name;
  int views_detected = 0;       // frames where the board was found
  int views_used = 0;           // frames used in the adjustment
  int corners_used = 0;         // inlier corners in the adjustment
  int views_rejected = 0;       // by the intrinsic calibration (outliers, oblique) or the view checks
  double intrinsics_rms_px = 0; // single-camera calibration RMS
  double rms_px = 0;            // reprojection RMS after the adjustment
  double max_error_px = 0;      // largest inlier corner error
  double coverage = 0;          // fraction of image cells (coverage_grid²) with used corners
  std::vector<int> coverage_cells;  // row-major grid of corner counts
  bool sees_floor_board = false;
  std::string note;             // e.g. "intrinsics from the nominal rig (too few views)"
};

struct RigCalibrationResult {
  RigCalibrationStatus status = RigCalibrationStatus::kFailed;
  Rig rig;                                      // valid when status == kOk
  std::vector<CameraCalibrationReport> cameras; // rig order
  std::vector<std::vector<std::string>> camera_groups;  // names, when disconnected
  int floor_frame = -1;
  int frames = 0;
  int frames_used = 0;
  double rms_px = 0;                            // over all inlier corners
  int outliers = 0;
  std::string bundle_summary;
  std::vector<std::string> issues;              // unreadable frames, cameras without intrinsics, ...
  std::string message;                          // what went wrong and what to film, for the operator
  double seconds = 0;
  std::string Summary() const;
};

// Frames where the board lies on the floor, as indices into the observations (0-based): `origin`
// defines the world frame, `others` only the floor plane.
struct FloorFrames {
  int origin = -1;
  std::vector<int> others;
  FloorFrames(int origin_frame = -1, std::vector<int> other_frames = {})  // NOLINT: an int is the common case
      : origin(origin_frame), others(std::move(other_frames)) {}
};

// Runs steps 2-4 on detections already made. `nominal` gives the camera names, serials, image sizes and
// the capture volume (and fallback intrinsics for a camera with too few views of its own).
RigCalibrationResult CalibrateRig(const Rig& nominal, const CalibrationBoard& board,
                                  const BoardObservations& observations, const FloorFrames& floor,
                                  const RigCalibrationOptions& options,
                                  const std::function<void(const std::string&)>& progress = nullptr);

// Whole pipeline on a session: reads the board and the floor frame from session.json.
RigCalibrationResult CalibrateSession(const Session& session, const RigCalibrationOptions& options,
                                      const std::function<void(const std::string&)>& progress = nullptr);

// Board and floor frame as written in session.json (throws InputError naming the field).
CalibrationBoard SessionCalibrationBoard(const Session& session);
int SessionFloorFrame(const Session& session);  // -1 when absent
std::vector<int> SessionFloorFrames(const Session& session);  // "floor_frames", empty when absent

// The report as JSON (docs/formats.md, "Calibration report").
std::string CalibrationReportToJson(const RigCalibrationResult& result);

}  // namespace hullcap
