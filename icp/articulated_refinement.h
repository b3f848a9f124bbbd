// Articulated refinement after the hierarchical pass: one Gauss-Newton ICP over every joint at once
// (the root's 6 DOF and a full rotation about each joint centre), so a parent's small error is
// corrected by its children's points instead of being passed down the chain. Not in the paper: the
// hierarchy gives the starting pose (and the robustness); this removes the error it accumulates.
//
// Each data point (of an evenly strided budget) is labelled with the segment whose posed surface is
// nearest, the labels renewed every label_every iterations. Each iteration pairs data -> model within
// the label (against the segment's pairing subset, IcpModelOptions::pairing_spacing) and model ->
// data (each segment's samples to the nearest data point of its own label), trims, and solves the
// linearised point-to-plane (+ small point-to-point) problem for all joints together. A point on
// segment j moves with the root's translation and the rotations of j and all its ancestors about
// their centres, which keeps every child's centre on its parent.
#pragma once

#include "icp/icp_model.h"
#include "icp/point_tree.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace hullcap {

struct RefineOptions {
  int iterations = 8;                // >= 0; 0 = no refinement (the paper's hierarchy alone)
  double gate = 0.03;                // metres: pairs farther apart are dropped, > 0
  double label_distance = 0.05;      // metres: data farther than this from every segment is ignored, > 0
  double normal_min_dot = 0.3;       // in [-1, 1]
  double trim_fraction = 0.9;        // in (0, 1]
  double robust_scale = 0.0;         // metres: Cauchy weight 1 / (1 + (d / scale)^2); 0 = off
  double point_to_point_weight = 0.1;  // >= 0
  double damping = 1e-3;             // >= 0, relative to the mean diagonal of each joint's block
  int max_samples = 120;             // model samples per segment per iteration (evenly strided), >= 1
  int max_data_points = 3000;        // data points labelled per iteration (evenly strided), >= 1
  // The first coarse_iterations label only coarse_data_points (the pose moves most then and needs
  // fewer pairs to move right); the rest use max_data_points. coarse_iterations in [0, iterations].
  int coarse_iterations = 4;
  int coarse_data_points = 1500;     // >= 1
  // Data points are labelled afresh every label_every iterations (and when the budget changes);
  // between, the labels of the last labelling are kept. >= 1; 1 = every iteration.
  int label_every = 2;
  double converged_angle = 5e-4;     // radians: stop when no joint turns more than this ...
  double converged_shift = 1e-4;     // ... and the root moves less than this (metres)
  int min_pairs = 20;                // an iteration with fewer pairs than this stops the refinement, >= 1
  std::string Check() const;         // empty when valid, else a sentence naming the field
};

// The frame's sparse data: points, unit normals and their tree.
struct SparseData {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  PointTree tree;
};

struct RefineResult {
  int iterations = 0;
  bool converged = false;
  int pairs = 0;             // pairs of the last iteration (after trimming)
  double rms = 0;            // metres: point-to-plane RMS of the last iteration's pairs
  double max_correction = 0; // radians: largest total change of a joint's world rotation
};

// world_from_joint: in/out, one placement per joint, consistent with the model's chain (every
// child's origin on its parent's point); stays consistent.
RefineResult RefineArticulated(const IcpModel& model, const SparseData& data, const RefineOptions& options,
                               std::vector<Eigen::Isometry3d>* world_from_joint);

}  // namespace hullcap
