#include "tests/support/pcl_baseline.h"

#include "common/input_error.h"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <chrono>

namespace hullcap {

std::string PclBaselineOptions::Check() const {
  if (!(max_correspondence_distance > 0)) return "'max_correspondence_distance' must be positive.";
  if (max_iterations < 1) return "'max_iterations' must be at least 1.";
  if (!(transformation_epsilon >= 0) || !(fitness_epsilon >= 0)) return "the epsilons must be >= 0.";
  if (max_model_points < 3) return "'max_model_points' must be at least 3.";
  return "";
}

PclBaselineResult FitSegmentsWithPcl(const IcpModel& model, const std::vector<Eigen::Vector3f>& points,
                                     const std::vector<Eigen::Isometry3d>& initial, const PclBaselineOptions& o) {
  const std::string problem = o.Check();
  if (!problem.empty()) throw InputError("PCL baseline options: " + problem);
  const int n = model.SegmentCount();
  if (int(initial.size()) != n) throw InputError("PCL baseline: one initial placement per segment is needed.");
  const auto t0 = std::chrono::steady_clock::now();
  PclBaselineResult r;
  r.world_from_joint = initial;
  r.converged.assign(n, false);
  r.fitness.assign(n, 0.0);
  if (points.empty()) return r;
  // A segment that finds too few pairs is an expected outcome here (its fitness says so); keep PCL's
  // per-call console messages out of the output.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);

  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr target(new Cloud);
  target->reserve(points.size());
  for (const Eigen::Vector3f& p : points) target->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  // One tree for the target, shared by every segment's ICP (PCL would otherwise rebuild it each time).
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(target);

  for (int j = 0; j < n; ++j) {
    const SegmentSurface& s = model.segment(j);
    Cloud::Ptr source(new Cloud);
    const std::size_t stride = std::max<std::size_t>(1, (s.samples.size() + o.max_model_points - 1) / o.max_model_points);
    for (std::size_t k = 0; k < s.samples.size(); k += stride) {
      const Eigen::Vector3f p = (initial[j] * s.points[s.samples[k]].cast<double>()).cast<float>();
      source->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    }
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(source);
    icp.setInputTarget(target);
    icp.setSearchMethodTarget(tree, true);
    icp.setMaxCorrespondenceDistance(o.max_correspondence_distance);
    icp.setMaximumIterations(o.max_iterations);
    icp.setTransformationEpsilon(o.transformation_epsilon);
    icp.setEuclideanFitnessEpsilon(o.fitness_epsilon);
    Cloud aligned;
    icp.align(aligned);
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    delta.matrix() = icp.getFinalTransformation().cast<double>();
    r.world_from_joint[j] = delta * initial[j];
    r.converged[j] = icp.hasConverged();
    r.fitness[j] = icp.getFitnessScore(o.max_correspondence_distance);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hullcap
