// Nearest-neighbour search over a fixed set of 3-D points: the one adaptor between hullcap and its
// KD-tree library (nanoflann, included only by point_tree.cpp), so no nanoflann type leaks out.
// Built once (O(n log n)); queries are const and may run concurrently from several threads.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace hullcap {

class PointTree {
 public:
  PointTree();
  // Copies the points (metres) and builds the tree.
  explicit PointTree(const std::vector<Eigen::Vector3f>& points);
  ~PointTree();
  PointTree(PointTree&&) noexcept;
  PointTree& operator=(PointTree&&) noexcept;

  int size() const;
  const Eigen::Vector3f& point(int i) const;

  // Index of the nearest point strictly closer than max_distance whose `excluded` entry is 0
  // (`excluded` may be null; it has size() entries), or -1. *distance_sq receives the squared
  // distance of the point found.
  int Nearest(const Eigen::Vector3f& query, float max_distance, float* distance_sq,
              const std::uint8_t* excluded = nullptr) const;
  // Indices of all points closer than radius to the query (appended to *out, unsorted).
  void Within(const Eigen::Vector3f& query, float radius, std::vector<int>* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hullcap
