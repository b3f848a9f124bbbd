// ICP of one rigid body (one segment, or several moving together) against a frame's surface points:
// either free (6 DOF, for the root) or a rotation about a fixed pivot (the joint centre, for every
// other segment). The building block of hierarchical_icp.h (the paper's section 3.2).
//
// Each iteration pairs points both ways and solves one linearised least-squares step:
//   model -> data: every model sample finds its nearest data point that no fitted segment has claimed;
//   data -> model: every unclaimed data point of the sparse set near the body finds its nearest model
//                  point (this pulls thin limbs onto data the model does not yet overlap).
// Pairs farther than the current gate (shrinking from start_distance to end_distance), with normals
// that disagree, or in the worst (1 - trim_fraction) by distance are dropped. The residual is
// point-to-plane (along the data normal for model->data pairs, the model normal for data->model) plus a
// small point-to-point term that keeps directions the plane term cannot see (a cylinder's twist) tied.
#pragma once

#include "icp/icp_model.h"
#include "icp/point_tree.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap {

struct IcpSchedule {
  double start_distance = 0.12;     // metres: correspondence gate of the first iteration, >= end_distance
  double end_distance = 0.025;      // metres: gate of the last iterations and of the final inlier count, > 0
  double shrink = 0.8;              // gate multiplier per iteration, in (0, 1]
  double normal_min_dot = 0.3;      // a pair's normals must have dot >= this, in [-1, 1]
  double trim_fraction = 0.9;       // fraction of pairs kept (the closest), in (0, 1]
  bool model_to_data = true;        // at least one direction must be on
  bool data_to_model = true;
  int max_iterations = 30;          // >= 1
  int max_samples = 150;            // model samples used per iteration (evenly strided), >= 1
  int max_data_points = 300;        // data points tried for data-to-model pairs per iteration, >= 1
  double converged_angle = 1e-4;    // radians: a step smaller than this at the final gate stops ...
  double converged_shift = 1e-4;    // ... metres, together with this (free motion only)
  double point_to_point_weight = 0.1;  // >= 0, relative to the point-to-plane term
  double damping = 1e-4;            // >= 0: Levenberg damping, relative to the mean diagonal
  bool evaluate = true;             // count the inliers of the result (off: the caller needs the motion only)
  std::string Check() const;        // empty when valid, else a sentence naming the field
};

// The frame's data as seen by one fit: points and normals, their tree, the claimed mask (points
// explained by segments already fitted) and the sparse mask (the data-to-model subset).
struct FrameDataView {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  const std::vector<Eigen::Vector3f>* normals = nullptr;
  const PointTree* tree = nullptr;
  const std::uint8_t* claimed = nullptr;  // 1 = claimed; may be null
  const std::uint8_t* sparse = nullptr;   // 1 = in the data-to-model subset; null = every point
};

// A rigid body made of segment surfaces, each at its current world placement (of its joint frame).
struct IcpBody {
  std::vector<const SegmentSurface*> parts;
  std::vector<Eigen::Isometry3d> world_from_part;
};

enum class IcpMotion { kFree, kRotationAboutPivot };

struct BodyFitResult {
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();  // world -> world motion found
  int iterations = 0;
  bool converged = false;
  int samples = 0;            // model samples of the body
  int inliers = 0;            // samples with an unclaimed data point within end_distance, normals agreeing
  double inlier_ratio = 0;    // inliers / samples
  double rms = 0;             // metres: point-to-plane RMS of the inliers
  int data_pairs = 0;         // data-to-model pairs of the last iteration
};

// Fits the body. With kRotationAboutPivot the motion is a rotation about `pivot` (world metres).
BodyFitResult FitBody(const IcpBody& body, IcpMotion motion, const Eigen::Vector3d& pivot, const FrameDataView& data,
                      const IcpSchedule& schedule);

// Inlier count of the body at its placement (no fitting): samples whose nearest unclaimed data point
// is within `distance` and agrees in normal; also the point-to-plane RMS of those.
BodyFitResult EvaluateBody(const IcpBody& body, const FrameDataView& data, double distance, double normal_min_dot);

// Marks (in *claimed) the data points explained by the body: within `distance` of a body point with
// normals agreeing (dot >= normal_min_dot). Returns the number newly claimed.
int ClaimExplainedPoints(const IcpBody& body, const FrameDataView& data, double distance, double normal_min_dot,
                         std::vector<std::uint8_t>* claimed);

}  // namespace hullcap
