#include "rigs/calibration/bundle_adjustment.h"

#include "common/input_error.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

namespace hullcap {

std::string BundleAdjustmentOptions::Check() const {
  if (!(huber_px > 0)) return "huber_px must be positive (pixels)";
  if (!(outlier_px > 0)) return "outlier_px must be positive (pixels)";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (threads < 0) return "threads must not be negative";
  return {};
}

namespace {

struct CornerResidual {
  CornerResidual(const Eigen::Vector3d& X, const Eigen::Vector2d& uv) : X_(X), uv_(uv) {}
  template <typename T>
  bool operator()(const T* intr, const T* dist, const T* cam, const T* board, T* residual) const {
    const T Xb[3] = {T(X_.x()), T(X_.y()), T(X_.z())};
    T Xw[3], Xc[3];
    ceres::AngleAxisRotatePoint(board, Xb, Xw);
    for (int i = 0; i < 3; ++i) Xw[i] += board[3 + i];
    ceres::AngleAxisRotatePoint(cam, Xw, Xc);
    for (int i = 0; i < 3; ++i) Xc[i] += cam[3 + i];
    const T x = Xc[0] / Xc[2], y = Xc[1] / Xc[2];
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4]));
    const T xd = x * radial + T(2) * dist[2] * x * y + dist[3] * (r2 + T(2) * x * x);
    const T yd = y * radial + dist[2] * (r2 + T(2) * y * y) + T(2) * dist[3] * x * y;
    residual[0] = intr[0] * xd + intr[2] - T(uv_.x());
    residual[1] = intr[1] * yd + intr[3] - T(uv_.y());
    return true;
  }
  Eigen::Vector3d X_;
  Eigen::Vector2d uv_;
};

// A board lying on the floor elsewhere: world point = RotZ(yaw) · Y + (x, y, 0), where Y is the corner
// where it would be at the fixed floor board's pose; params (x, y, yaw).
struct FloorCornerResidual {
  FloorCornerResidual(const Eigen::Vector3d& Y, const Eigen::Vector2d& uv) : inner_(Y, uv) {}
  template <typename T>
  bool operator()(const T* intr, const T* dist, const T* cam, const T* floor, T* residual) const {
    const T board[6] = {T(0), T(0), floor[2], floor[0], floor[1], T(0)};
    return inner_(intr, dist, cam, board, residual);
  }
  CornerResidual inner_;
};

std::array<double, 6> ToParams(const Eigen::Isometry3d& T) {
  const Eigen::AngleAxisd aa(T.linear());
  const Eigen::Vector3d r = aa.angle() * aa.axis();
  return {r.x(), r.y(), r.z(), T.translation().x(), T.translation().y(), T.translation().z()};
}

Eigen::Isometry3d FromParams(const std::array<double, 6>& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r(p[0], p[1], p[2]);
  if (r.norm() > 0) T.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return T;
}

}  // namespace

BundleAdjustmentResult BundleAdjust(const BundleProblem& p, const BundleAdjustmentOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("bundle adjustment options: " + err);
  const auto start = std::chrono::steady_clock::now();
  const int C = int(p.cameras.size()), F = int(p.world_from_board.size());
  std::vector<std::array<double, 4>> intr(C);
  std::vector<std::array<double, 5>> dist(C);
  std::vector<std::array<double, 6>> cam(C), board(F);
  for (int c = 0; c < C; ++c) {
    const BundleCamera& bc = p.cameras[c];
    intr[c] = {bc.K(0, 0), bc.K(1, 1), bc.K(0, 2), bc.K(1, 2)};
    dist[c] = bc.dist;
    cam[c] = ToParams(bc.cam_from_world);
  }
  for (int f = 0; f < F; ++f)
    if (p.world_from_board[f]) board[f] = ToParams(*p.world_from_board[f]);
  // Boards on the floor: (x, y, yaw) from the initial pose relative to the fixed floor board.
  std::vector<bool> on_floor(F, false);
  std::vector<std::array<double, 3>> floor(F, {0, 0, 0});
  for (int f : p.floor_frames) {
    if (f < 0 || f >= F || f == p.fixed_frame || !p.world_from_board[f]) continue;
    on_floor[f] = true;
    const Eigen::Isometry3d rel = *p.world_from_board[f] * p.world_from_fixed_board.inverse();
    floor[f] = {rel.translation().x(), rel.translation().y(), std::atan2(rel.linear()(1, 0), rel.linear()(0, 0))};
  }

  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> blocks(p.observations.size(), nullptr);
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const BundleObservation& ob = p.observations[i];
    if (!p.cameras[ob.camera].used || !p.world_from_board[ob.frame]) continue;
    if (on_floor[ob.frame]) {
      auto* cost = new ceres::AutoDiffCostFunction<FloorCornerResidual, 2, 4, 5, 6, 3>(
          new FloorCornerResidual(p.world_from_fixed_board * p.board.CornerPosition(ob.corner_id), ob.uv));
      blocks[i] = problem.AddResidualBlock(cost, new ceres::HuberLoss(o.huber_px), intr[ob.camera].data(),
                                           dist[ob.camera].data(), cam[ob.camera].data(), floor[ob.frame].data());
      continue;
    }
    auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 2, 4, 5, 6, 6>(
        new CornerResidual(p.board.CornerPosition(ob.corner_id), ob.uv));
    blocks[i] = problem.AddResidualBlock(cost, new ceres::HuberLoss(o.huber_px), intr[ob.camera].data(),
                                         dist[ob.camera].data(), cam[ob.camera].data(), board[ob.frame].data());
  }
  for (int c = 0; c < C; ++c) {
    if (!problem.HasParameterBlock(intr[c].data())) continue;
    if (o.fix_intrinsics) {
      problem.SetParameterBlockConstant(intr[c].data());
      problem.SetParameterBlockConstant(dist[c].data());
    } else if (o.fix_k3) {
      dist[c][4] = 0;
      problem.SetManifold(dist[c].data(), new ceres::SubsetManifold(5, {4}));
    }
  }
  if (p.fixed_frame >= 0 && problem.HasParameterBlock(board[p.fixed_frame].data()))
    problem.SetParameterBlockConstant(board[p.fixed_frame].data());

  auto residual_of = [&](std::size_t i) -> Eigen::Vector2d {
    const BundleObservation& ob = p.observations[i];
    double out[2];
    if (on_floor[ob.frame]) {
      FloorCornerResidual r(p.world_from_fixed_board * p.board.CornerPosition(ob.corner_id), ob.uv);
      r(intr[ob.camera].data(), dist[ob.camera].data(), cam[ob.camera].data(), floor[ob.frame].data(), out);
    } else {
      CornerResidual r(p.board.CornerPosition(ob.corner_id), ob.uv);
      r(intr[ob.camera].data(), dist[ob.camera].data(), cam[ob.camera].data(), board[ob.frame].data(), out);
    }
    return {out[0], out[1]};
  };
  auto rms = [&](const std::vector<bool>* inlier) {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < p.observations.size(); ++i) {
      if (!blocks[i] || (inlier && !(*inlier)[i])) continue;
      sum += residual_of(i).squaredNorm();
      ++n;
    }
    return n ? std::sqrt(sum / n) : 0.0;
  };

  BundleAdjustmentResult result;
  result.initial_rms_px = rms(nullptr);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SPARSE_SCHUR
                                                                                               : ceres::DENSE_SCHUR;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  ceres::Solver::Summary first, second;
  ceres::Solve(so, &problem, &first);
  // Drop corners that still do not fit (mis-detections, smeared corners), then solve again.
  result.inlier.assign(p.observations.size(), false);
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    if (!blocks[i]) continue;
    if (residual_of(i).norm() > o.outlier_px) {
      problem.RemoveResidualBlock(blocks[i]);
      ++result.outliers;
    } else {
      result.inlier[i] = true;
    }
  }
  ceres::Solve(so, &problem, &second);
  result.converged = second.termination_type == ceres::CONVERGENCE;
  result.iterations = int(first.iterations.size() + second.iterations.size());
  result.final_rms_px = rms(&result.inlier);
  result.residual_px.assign(p.observations.size(), Eigen::Vector2d::Zero());
  for (std::size_t i = 0; i < p.observations.size(); ++i)
    if (blocks[i]) result.residual_px[i] = residual_of(i);
  result.cameras = p.cameras;
  for (int c = 0; c < C; ++c) {
    BundleCamera& bc = result.cameras[c];
    if (!bc.used) continue;
    bc.K << intr[c][0], 0, intr[c][2], 0, intr[c][1], intr[c][3], 0, 0, 1;
    bc.dist = dist[c];
    bc.cam_from_world = FromParams(cam[c]);
  }
  result.world_from_board.assign(F, std::nullopt);
  for (int f = 0; f < F; ++f) {
    if (!p.world_from_board[f]) continue;
    if (on_floor[f]) {
      Eigen::Isometry3d rel = Eigen::Isometry3d::Identity();
      rel.linear() = Eigen::AngleAxisd(floor[f][2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
      rel.translation() = Eigen::Vector3d(floor[f][0], floor[f][1], 0);
      result.world_from_board[f] = rel * p.world_from_fixed_board;
    } else {
      result.world_from_board[f] = FromParams(board[f]);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ostringstream ss;
  ss << "bundle adjustment: " << problem.NumResidualBlocks() << " corners, " << result.outliers << " outliers dropped, RMS "
     << result.initial_rms_px << " -> " << result.final_rms_px << " px, " << result.iterations << " iterations, "
     << (result.converged ? "converged" : "did not converge (" + second.message + ")");
  result.summary = ss.str();
  return result;
}

}  // namespace hullcap
