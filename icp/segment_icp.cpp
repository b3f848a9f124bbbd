#include "icp/segment_icp.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace hullcap {

std::string IcpSchedule::Check() const {
  if (!(end_distance > 0)) return "'end_distance' must be positive.";
  if (!(start_distance >= end_distance)) return "'start_distance' must be at least 'end_distance'.";
  if (!(shrink > 0 && shrink <= 1)) return "'shrink' must be in (0, 1].";
  if (!(normal_min_dot >= -1 && normal_min_dot <= 1)) return "'normal_min_dot' must be in [-1, 1].";
  if (!(trim_fraction > 0 && trim_fraction <= 1)) return "'trim_fraction' must be in (0, 1].";
  if (!model_to_data && !data_to_model) return "at least one of 'model_to_data' and 'data_to_model' must be on.";
  if (max_iterations < 1) return "'max_iterations' must be at least 1.";
  if (max_samples < 1) return "'max_samples' must be at least 1.";
  if (max_data_points < 1) return "'max_data_points' must be at least 1.";
  if (!(converged_angle >= 0) || !(converged_shift >= 0)) return "'converged_angle' and 'converged_shift' must be >= 0.";
  if (!(point_to_point_weight >= 0)) return "'point_to_point_weight' must be >= 0.";
  if (!(damping >= 0)) return "'damping' must be >= 0.";
  return "";
}

namespace {

struct Pair {
  Eigen::Vector3f x;  // model point, world (current placement)
  Eigen::Vector3f d;  // data point, world
  Eigen::Vector3f n;  // plane normal, world
  float dist2;
};

struct PartPlacement {
  Eigen::Matrix3f R;  // world_from_part rotation
  Eigen::Vector3f t;
};

std::vector<PartPlacement> Placements(const IcpBody& body, const Eigen::Isometry3d& delta) {
  std::vector<PartPlacement> out(body.parts.size());
  for (std::size_t p = 0; p < body.parts.size(); ++p) {
    const Eigen::Isometry3d T = delta * body.world_from_part[p];
    out[p].R = T.linear().cast<float>();
    out[p].t = T.translation().cast<float>();
  }
  return out;
}

// World bounding sphere of the whole body (union of the parts' spheres).
void BodySphere(const IcpBody& body, const std::vector<PartPlacement>& pl, Eigen::Vector3f* c, float* r) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
  for (std::size_t p = 0; p < body.parts.size(); ++p) {
    const Eigen::Vector3f w = pl[p].R * body.parts[p]->centre + pl[p].t;
    lo = lo.cwiseMin(w - Eigen::Vector3f::Constant(body.parts[p]->radius));
    hi = hi.cwiseMax(w + Eigen::Vector3f::Constant(body.parts[p]->radius));
  }
  *c = 0.5f * (lo + hi);
  *r = 0.5f * (hi - lo).norm();
}

void ModelToData(const IcpBody& body, const std::vector<PartPlacement>& pl, const FrameDataView& data, float gate,
                 float min_dot, int max_samples, std::vector<Pair>* pairs) {
  int total = 0;
  for (const SegmentSurface* s : body.parts) total += int(s->samples.size());
  const std::size_t stride = std::max(1, (total + max_samples - 1) / max_samples);
  for (std::size_t p = 0; p < body.parts.size(); ++p) {
    const SegmentSurface& s = *body.parts[p];
    for (std::size_t i = 0; i < s.samples.size(); i += stride) {
      const int k = s.samples[i];
      const Eigen::Vector3f x = pl[p].R * s.points[k] + pl[p].t;
      float d2 = 0;
      const int j = data.tree->Nearest(x, gate, &d2, data.claimed);
      if (j < 0) continue;
      const Eigen::Vector3f& nd = (*data.normals)[j];
      if ((pl[p].R * s.normals[k]).dot(nd) < min_dot) continue;
      pairs->push_back({x, (*data.points)[j], nd, d2});
    }
  }
}

void DataToModel(const IcpBody& body, const std::vector<PartPlacement>& pl, const FrameDataView& data,
                 const std::vector<int>& region, float gate, float min_dot, int max_points, std::vector<Pair>* pairs) {
  const std::size_t stride = std::max<std::size_t>(1, (region.size() + max_points - 1) / max_points);
  for (std::size_t r = 0; r < region.size(); r += stride) {
    const int j = region[r];
    if (data.claimed && data.claimed[j]) continue;
    if (data.sparse && !data.sparse[j]) continue;
    const Eigen::Vector3f& d = (*data.points)[j];
    int best_part = -1, best_k = -1;
    float best_d2 = gate * gate;
    for (std::size_t p = 0; p < body.parts.size(); ++p) {
      // A part whose bounding sphere is farther than the best so far cannot do better (most of a
      // turning segment's region lies away from where the segment is now).
      const float reach = body.parts[p]->radius + std::sqrt(best_d2);
      if ((d - (pl[p].R * body.parts[p]->centre + pl[p].t)).squaredNorm() >= reach * reach) continue;
      const Eigen::Vector3f q = pl[p].R.transpose() * (d - pl[p].t);
      float d2 = 0;
      const int k = body.parts[p]->tree.Nearest(q, std::sqrt(best_d2), &d2);
      if (k >= 0 && d2 < best_d2) {
        best_d2 = d2;
        best_part = int(p);
        best_k = k;
      }
    }
    if (best_k < 0) continue;
    const SegmentSurface& s = *body.parts[best_part];
    const Eigen::Vector3f nm = pl[best_part].R * s.normals[best_k];
    if (nm.dot((*data.normals)[j]) < min_dot) continue;
    pairs->push_back({pl[best_part].R * s.points[best_k] + pl[best_part].t, d, nm, best_d2});
  }
}

// Drops claimed points (and points outside the sparse set) from a region, keeping the order.
void KeepAvailable(const FrameDataView& data, std::vector<int>* region) {
  std::size_t w = 0;
  for (int j : *region)
    if (!(data.claimed && data.claimed[j]) && !(data.sparse && !data.sparse[j])) (*region)[w++] = j;
  region->resize(w);
}

void Trim(std::vector<Pair>* pairs, double keep) {
  if (keep >= 1.0 || pairs->size() < 10) return;
  const std::size_t n = std::max<std::size_t>(1, std::size_t(std::ceil(keep * pairs->size())));
  std::nth_element(pairs->begin(), pairs->begin() + (n - 1), pairs->end(),
                   [](const Pair& a, const Pair& b) { return a.dist2 < b.dist2; });
  pairs->resize(n);
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

// One Gauss-Newton step; returns the world motion increment.
Eigen::Isometry3d SolveStep(const std::vector<Pair>& pairs, IcpMotion motion, const Eigen::Vector3d& pivot,
                            const IcpSchedule& s) {
  const double wpp = s.point_to_point_weight;
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  if (pairs.empty()) return step;
  // The point-to-point term's Jacobian is -[a]x (rotation) or [-[a]x, I] (free motion), so its
  // normal equations are sums of |a|^2, a a^T, a, a x e and e: accumulated per pair, assembled once.
  double a2 = 0;
  Eigen::Matrix3d aa = Eigen::Matrix3d::Zero();
  Eigen::Vector3d a_sum = Eigen::Vector3d::Zero(), axe = Eigen::Vector3d::Zero(), e_sum = Eigen::Vector3d::Zero();
  if (motion == IcpMotion::kRotationAboutPivot) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const Pair& pr : pairs) {
      const Eigen::Vector3d a = pr.x.cast<double>() - pivot;
      const Eigen::Vector3d e = (pr.x - pr.d).cast<double>();
      const Eigen::Vector3d n = pr.n.cast<double>();
      const Eigen::Vector3d J = a.cross(n);
      const double r = e.dot(n);
      H.noalias() += J * J.transpose();
      g += J * r;
      a2 += a.squaredNorm();
      aa.noalias() += a * a.transpose();
      axe += a.cross(e);
    }
    if (wpp > 0) {
      H += wpp * (a2 * Eigen::Matrix3d::Identity() - aa);
      g += wpp * axe;
    }
    H.diagonal().array() += s.damping * H.trace() / 3.0 + 1e-12;
    const Eigen::Vector3d w = -H.ldlt().solve(g);
    const Eigen::Matrix3d R = ExpSO3(w);
    step.linear() = R;
    step.translation() = pivot - R * pivot;
    return step;
  }
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  for (const Pair& pr : pairs) c0 += pr.x.cast<double>();
  c0 /= double(pairs.size());
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  for (const Pair& pr : pairs) {
    const Eigen::Vector3d a = pr.x.cast<double>() - c0;
    const Eigen::Vector3d e = (pr.x - pr.d).cast<double>();
    const Eigen::Vector3d n = pr.n.cast<double>();
    Eigen::Matrix<double, 6, 1> J;
    J << a.cross(n), n;
    H.noalias() += J * J.transpose();
    g += J * e.dot(n);
    a2 += a.squaredNorm();
    aa.noalias() += a * a.transpose();
    a_sum += a;
    axe += a.cross(e);
    e_sum += e;
  }
  if (wpp > 0) {
    // [-[a]x, I]^T [-[a]x, I] = [[|a|^2 I - a a^T, [a]x], [-[a]x, I]], and its transpose times e is [a x e; e].
    H.topLeftCorner<3, 3>() += wpp * (a2 * Eigen::Matrix3d::Identity() - aa);
    H.topRightCorner<3, 3>() += wpp * Skew(a_sum);
    H.bottomLeftCorner<3, 3>() -= wpp * Skew(a_sum);
    H.bottomRightCorner<3, 3>() += wpp * double(pairs.size()) * Eigen::Matrix3d::Identity();
    g.head<3>() += wpp * axe;
    g.tail<3>() += wpp * e_sum;
  }
  H.diagonal().array() += s.damping * H.trace() / 6.0 + 1e-12;
  const Eigen::Matrix<double, 6, 1> x = -H.ldlt().solve(g);
  const Eigen::Matrix3d R = ExpSO3(x.head<3>());
  step.linear() = R;
  step.translation() = c0 + x.tail<3>() - R * c0;
  return step;
}

}  // namespace

BodyFitResult EvaluateBody(const IcpBody& body, const FrameDataView& data, double distance, double normal_min_dot) {
  BodyFitResult r;
  const std::vector<PartPlacement> pl = Placements(body, Eigen::Isometry3d::Identity());
  std::vector<Pair> pairs;
  ModelToData(body, pl, data, float(distance), float(normal_min_dot), 1 << 30, &pairs);
  for (const SegmentSurface* s : body.parts) r.samples += int(s->samples.size());
  r.inliers = int(pairs.size());
  r.inlier_ratio = r.samples ? double(r.inliers) / r.samples : 0.0;
  double sum = 0;
  for (const Pair& p : pairs) {
    const double e = (p.x - p.d).dot(p.n);
    sum += e * e;
  }
  r.rms = pairs.empty() ? 0.0 : std::sqrt(sum / pairs.size());
  return r;
}

BodyFitResult FitBody(const IcpBody& body, IcpMotion motion, const Eigen::Vector3d& pivot, const FrameDataView& data,
                      const IcpSchedule& s) {
  BodyFitResult result;
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  std::vector<Pair> pairs;
  std::vector<int> region;
  // For a rotation about the pivot the body stays inside one sphere about the pivot whatever the
  // rotation, so the data-to-model region is found once.
  std::vector<PartPlacement> pl = Placements(body, delta);
  if (s.data_to_model && motion == IcpMotion::kRotationAboutPivot) {
    float reach = 0;
    for (std::size_t p = 0; p < body.parts.size(); ++p) {
      const Eigen::Vector3f w = pl[p].R * body.parts[p]->centre + pl[p].t;
      reach = std::max(reach, (w - pivot.cast<float>()).norm() + body.parts[p]->radius);
    }
    data.tree->Within(pivot.cast<float>(), reach + float(s.start_distance), &region);
    KeepAvailable(data, &region);
  }
  double gate = s.start_distance;
  for (int it = 0; it < s.max_iterations; ++it) {
    pl = Placements(body, delta);
    pairs.clear();
    if (s.model_to_data) ModelToData(body, pl, data, float(gate), float(s.normal_min_dot), s.max_samples, &pairs);
    const std::size_t m2d = pairs.size();
    if (s.data_to_model) {
      if (motion == IcpMotion::kFree) {
        region.clear();
        Eigen::Vector3f c;
        float r;
        BodySphere(body, pl, &c, &r);
        data.tree->Within(c, r + float(gate), &region);
        KeepAvailable(data, &region);
      }
      DataToModel(body, pl, data, region, float(gate), float(s.normal_min_dot), s.max_data_points, &pairs);
    }
    result.data_pairs = int(pairs.size() - m2d);
    result.iterations = it + 1;
    if (pairs.size() < 6) break;
    Trim(&pairs, s.trim_fraction);
    const Eigen::Isometry3d step = SolveStep(pairs, motion, pivot, s);
    delta = step * delta;
    const double angle = Eigen::AngleAxisd(step.linear()).angle();
    const double shift = motion == IcpMotion::kFree ? step.translation().norm() : 0.0;
    const bool at_final_gate = gate <= s.end_distance * 1.0000001;
    if (at_final_gate && angle < s.converged_angle && shift < s.converged_shift) {
      result.converged = true;
      break;
    }
    gate = std::max(s.end_distance, gate * s.shrink);
  }
  result.delta = delta;
  if (!s.evaluate) return result;
  IcpBody moved = body;
  for (Eigen::Isometry3d& w : moved.world_from_part) w = delta * w;
  const BodyFitResult eval = EvaluateBody(moved, data, s.end_distance, s.normal_min_dot);
  result.samples = eval.samples;
  result.inliers = eval.inliers;
  result.inlier_ratio = eval.inlier_ratio;
  result.rms = eval.rms;
  return result;
}

int ClaimExplainedPoints(const IcpBody& body, const FrameDataView& data, double distance, double normal_min_dot,
                         std::vector<std::uint8_t>* claimed) {
  const std::vector<PartPlacement> pl = Placements(body, Eigen::Isometry3d::Identity());
  int count = 0;
  std::vector<int> region;
  for (std::size_t p = 0; p < body.parts.size(); ++p) {
    const SegmentSurface& s = *body.parts[p];
    region.clear();
    data.tree->Within(pl[p].R * s.centre + pl[p].t, s.radius + float(distance), &region);
    for (int j : region) {
      if ((*claimed)[j]) continue;
      const Eigen::Vector3f q = pl[p].R.transpose() * ((*data.points)[j] - pl[p].t);
      float d2 = 0;
      const int k = s.tree.Nearest(q, float(distance), &d2);
      if (k < 0) continue;
      if ((pl[p].R * s.normals[k]).dot((*data.normals)[j]) < normal_min_dot) continue;
      (*claimed)[j] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace hullcap
