#include "icp/point_tree.h"

#include <nanoflann.hpp>

#include <limits>

namespace hullcap {

namespace {

struct Cloud {
  std::vector<Eigen::Vector3f> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][int(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, std::uint32_t>;

// Nearest neighbour that skips excluded points: nanoflann prunes with worstDist(), so skipping a
// point simply leaves the bound where it was.
struct MaskedNearest {
  using DistanceType = float;
  using IndexType = std::uint32_t;
  float worst;
  std::uint32_t index = std::numeric_limits<std::uint32_t>::max();
  const std::uint8_t* excluded;
  std::size_t size() const { return index != std::numeric_limits<std::uint32_t>::max(); }
  bool full() const { return true; }
  bool addPoint(float dist, std::uint32_t i) {
    if (excluded && excluded[i]) return true;
    if (dist < worst) {
      worst = dist;
      index = i;
    }
    return true;
  }
  float worstDist() const { return worst; }
};

// Collects indices within a radius without building (index, distance) pairs.
struct IndexCollector {
  using DistanceType = float;
  using IndexType = std::uint32_t;
  float radius_sq;
  std::vector<int>* out;
  std::size_t size() const { return out->size(); }
  bool full() const { return true; }
  bool addPoint(float dist, std::uint32_t i) {
    if (dist < radius_sq) out->push_back(int(i));
    return true;
  }
  float worstDist() const { return radius_sq; }
};

}  // namespace

struct PointTree::Impl {
  Cloud cloud;
  std::unique_ptr<Tree> tree;
};

PointTree::PointTree() : impl_(std::make_unique<Impl>()) {}

PointTree::PointTree(const std::vector<Eigen::Vector3f>& points) : impl_(std::make_unique<Impl>()) {
  impl_->cloud.pts = points;
  impl_->tree = std::make_unique<Tree>(3, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(12));
}

PointTree::~PointTree() = default;
PointTree::PointTree(PointTree&&) noexcept = default;
PointTree& PointTree::operator=(PointTree&&) noexcept = default;

int PointTree::size() const { return int(impl_->cloud.pts.size()); }
const Eigen::Vector3f& PointTree::point(int i) const { return impl_->cloud.pts[i]; }

int PointTree::Nearest(const Eigen::Vector3f& query, float max_distance, float* distance_sq,
                       const std::uint8_t* excluded) const {
  if (!impl_->tree || impl_->cloud.pts.empty()) return -1;
  MaskedNearest r{max_distance * max_distance, std::numeric_limits<std::uint32_t>::max(), excluded};
  impl_->tree->findNeighbors(r, query.data(), nanoflann::SearchParams());
  if (!r.size()) return -1;
  if (distance_sq) *distance_sq = r.worst;
  return int(r.index);
}

void PointTree::Within(const Eigen::Vector3f& query, float radius, std::vector<int>* out) const {
  if (!impl_->tree || impl_->cloud.pts.empty()) return;
  IndexCollector c{radius * radius, out};
  impl_->tree->findNeighbors(c, query.data(), nanoflann::SearchParams());
}

}  // namespace hullcap
