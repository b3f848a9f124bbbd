#include "rigs/calibration/pose_graph.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

namespace hullcap {

bool SolveViewPose(const CalibrationBoard& board, const BoardDetection& d, const Eigen::Matrix3d& K,
                   const std::array<double, 5>& dist, ViewPose* pose) {
  if (d.size() < 4) return false;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < d.size(); ++i) {
    const Eigen::Vector3d p = board.CornerPosition(d.ids[i]);
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(d.corners[i].x(), d.corners[i].y());
  }
  cv::Mat Kcv, distcv(1, 5, CV_64F);
  cv::eigen2cv(K, Kcv);
  for (int i = 0; i < 5; ++i) distcv.at<double>(i) = dist[i];
  cv::Mat rvec, tvec;
  bool ok = false;
  try {
    ok = cv::solvePnP(object, image, Kcv, distcv, rvec, tvec, false, cv::SOLVEPNP_IPPE);
    if (ok) cv::solvePnPRefineLM(object, image, Kcv, distcv, rvec, tvec);
  } catch (const cv::Exception&) {
    return false;
  }
  if (!ok) return false;
  std::vector<cv::Point2d> proj;
  cv::projectPoints(object, rvec, tvec, Kcv, distcv, proj);
  double sum = 0;
  for (std::size_t i = 0; i < proj.size(); ++i) {
    const cv::Point2d e = proj[i] - image[i];
    sum += e.dot(e);
  }
  const Eigen::Vector3d r(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (t.z() <= 0) return false;
  pose->cam_from_board = Eigen::Isometry3d::Identity();
  if (r.norm() > 0) pose->cam_from_board.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  pose->cam_from_board.translation() = t;
  pose->corners = d.size();
  pose->rms_px = std::sqrt(sum / proj.size());
  const Eigen::Vector3d centre = pose->cam_from_board * board.Centre();
  const double c = std::abs(pose->cam_from_board.linear().col(2).dot(centre.normalized()));
  pose->view_angle_deg = std::acos(std::min(1.0, c)) * 180.0 / 3.14159265358979323846;
  return true;
}

namespace {
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) { return parent[x] == x ? x : parent[x] = Find(parent[x]); }
  void Join(int a, int b) { parent[Find(a)] = Find(b); }
};
}  // namespace

PoseGraphResult InitialPoses(int C, int F, const std::vector<ViewPose>& views, int floor_frame,
                             const Eigen::Isometry3d& world_from_floor_board) {
  PoseGraphResult out;
  out.cam_from_world.assign(C, std::nullopt);
  out.world_from_board.assign(F, std::nullopt);
  // Nodes: cameras 0..C-1, frames C..C+F-1. Adjacency lists of view indices.
  std::vector<std::vector<int>> adjacent(C + F);
  UnionFind uf(C + F);
  for (std::size_t i = 0; i < views.size(); ++i) {
    adjacent[views[i].camera].push_back(int(i));
    adjacent[C + views[i].frame].push_back(int(i));
    uf.Join(views[i].camera, C + views[i].frame);
  }
  // Camera groups.
  std::vector<std::vector<int>> groups;
  std::vector<int> root_group(C + F, -1);
  for (int c = 0; c < C; ++c) {
    const int r = uf.Find(c);
    if (root_group[r] < 0) {
      root_group[r] = int(groups.size());
      groups.emplace_back();
    }
    groups[root_group[r]].push_back(c);
  }
  std::vector<int> order(groups.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return groups[a].size() > groups[b].size(); });
  for (int g : order) out.camera_groups.push_back(groups[g]);
  if (floor_frame >= 0 && floor_frame < F && !adjacent[C + floor_frame].empty()) {
    const int floor_root = uf.Find(C + floor_frame);
    for (std::size_t g = 0; g < out.camera_groups.size(); ++g)
      if (uf.Find(out.camera_groups[g][0]) == floor_root) out.floor_group = int(g);
  }
  if (floor_frame < 0 || floor_frame >= F) return out;

  // Prim's maximum spanning tree from the floor board: strongest views first (many corners, low error).
  auto weight = [&](int v) { return views[v].corners / (1.0 + views[v].rms_px) * std::cos(views[v].view_angle_deg * 0.0174533); };
  std::vector<bool> known(C + F, false);
  std::priority_queue<std::pair<double, int>> queue;  // (weight, view)
  auto reach = [&](int node) {
    known[node] = true;
    for (int v : adjacent[node]) queue.push({weight(v), v});
  };
  out.world_from_board[floor_frame] = world_from_floor_board;
  reach(C + floor_frame);
  while (!queue.empty()) {
    const int v = queue.top().second;
    queue.pop();
    const ViewPose& vp = views[v];
    const int cam_node = vp.camera, frame_node = C + vp.frame;
    if (known[cam_node] && known[frame_node]) continue;
    if (known[frame_node]) {
      out.cam_from_world[vp.camera] = vp.cam_from_board * out.world_from_board[vp.frame]->inverse();
      reach(cam_node);
    } else {
      out.world_from_board[vp.frame] = out.cam_from_world[vp.camera]->inverse() * vp.cam_from_board;
      reach(frame_node);
    }
  }
  return out;
}

}  // namespace hullcap
