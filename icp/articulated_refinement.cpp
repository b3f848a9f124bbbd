#include "icp/articulated_refinement.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace hullcap {

std::string RefineOptions::Check() const {
  if (iterations < 0) return "'iterations' must be >= 0.";
  if (!(gate > 0)) return "'gate' must be positive.";
  if (!(label_distance > 0)) return "'label_distance' must be positive.";
  if (!(normal_min_dot >= -1 && normal_min_dot <= 1)) return "'normal_min_dot' must be in [-1, 1].";
  if (!(trim_fraction > 0 && trim_fraction <= 1)) return "'trim_fraction' must be in (0, 1].";
  if (!(point_to_point_weight >= 0)) return "'point_to_point_weight' must be >= 0.";
  if (!(damping >= 0)) return "'damping' must be >= 0.";
  if (max_samples < 1 || max_data_points < 1) return "'max_samples' and 'max_data_points' must be at least 1.";
  if (!(robust_scale >= 0)) return "'robust_scale' must be >= 0.";
  if (coarse_iterations < 0) return "'coarse_iterations' must be >= 0.";
  if (coarse_data_points < 1) return "'coarse_data_points' must be at least 1.";
  if (label_every < 1) return "'label_every' must be at least 1.";
  if (min_pairs < 1) return "'min_pairs' must be at least 1.";
  if (!(converged_angle >= 0) || !(converged_shift >= 0)) return "'converged_angle' and 'converged_shift' must be >= 0.";
  return "";
}

namespace {

struct Pair {
  int segment;
  Eigen::Vector3f x, d, n;
  float dist2;
};

Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

// A search radius just above d: the point found at distance d is found again.
float Above(float d) { return d * 1.0001f + 1e-7f; }

Eigen::Isometry3d RotationAbout(const Eigen::Vector3d& c, const Eigen::Vector3d& w) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double th = w.norm();
  if (th > 1e-15) T.linear() = Eigen::AngleAxisd(th, w / th).toRotationMatrix();
  T.translation() = c - T.linear() * c;
  return T;
}

// What one refinement keeps from iteration to iteration: the labels of the data points (and the
// last answers of their searches, which bound the next ones), each label's points and their tree,
// and the pairs.
struct RefineState {
  std::vector<std::vector<int>> chain;  // per joint: itself and its ancestors, root last
  std::vector<int> label;               // per data point: its segment, -1 = none
  std::vector<int> prev_sample, prev_label, prev_model;
  std::vector<std::vector<int>> members;  // per segment: the data points labelled with it
  std::vector<Eigen::Vector3f> member_points;
  std::vector<Eigen::Vector3f> posed;
  std::vector<int> posed_segment;
  std::vector<PointTree> own;  // per segment: tree over its members' points
  std::vector<Pair> pairs, grouped;
  int label_stride = 0, labelled_at = 0;
};

// The current placements in float, as the pairs are formed.
struct Placements {
  std::vector<Eigen::Matrix3f> R;
  std::vector<Eigen::Vector3f> t;
};

// Labels: every data point (of the stride) gets the segment of the nearest posed sample within
// label_distance; then one small tree per segment over its labelled points (a masked search of the
// whole tree would wade through everyone else's points).
void Relabel(const IcpModel& model, const SparseData& data, const RefineOptions& o, const Placements& P,
             int data_stride, RefineState* st) {
  const int n = model.kinematics().JointCount();
  const int nd = int(data.points.size());
  // Posed samples of every segment, and the nearest segment of each data point.
  st->posed.clear();
  st->posed_segment.clear();
  for (int j = 0; j < n; ++j) {
    const SegmentSurface& s = model.segment(j);
    const std::size_t stride = std::max<std::size_t>(1, (s.samples.size() + o.max_samples - 1) / o.max_samples);
    for (std::size_t q = 0; q < s.samples.size(); q += stride) {
      st->posed.push_back(P.R[j] * s.points[s.samples[q]] + P.t[j]);
      st->posed_segment.push_back(j);
    }
  }
  const PointTree posed_tree(st->posed);
  std::fill(st->label.begin(), st->label.end(), -1);
  for (int i = 0; i < nd; i += data_stride) {
    float d2;
    // The last labelling's answers bound this one's (the pose moved a little): a search that
    // starts with a tight bound prunes most of the tree, and finds the same point.
    float reach = float(o.label_distance);
    if (st->prev_sample[i] >= 0) reach = std::min(reach, Above((data.points[i] - st->posed[st->prev_sample[i]]).norm()));
    const int k = posed_tree.Nearest(data.points[i], reach, &d2);
    st->prev_sample[i] = k;
    if (k >= 0) st->label[i] = st->posed_segment[k];
  }
  for (auto& v : st->members) v.clear();
  for (int i = 0; i < nd; ++i)
    if (st->label[i] >= 0) st->members[st->label[i]].push_back(i);
  for (int j = 0; j < n; ++j) {
    st->member_points.clear();
    for (int i : st->members[j]) st->member_points.push_back(data.points[i]);
    st->own[j] = PointTree(st->member_points);
  }
}

// The pairs of one iteration, both ways within the labels: each labelled data point (of the
// stride) with the nearest point of its segment's pairing subset, and each segment's samples with
// the nearest data point of its own label; gated, normals agreeing.
void PairUp(const IcpModel& model, const SparseData& data, const RefineOptions& o, const Placements& P,
            int data_stride, RefineState* st) {
  const int n = model.kinematics().JointCount();
  const int nd = int(data.points.size());
  st->pairs.clear();
  for (int i = 0; i < nd; i += data_stride) {
    const int j = st->label[i];
    if (j < 0) continue;
    // Data -> model: the nearest point of the labelled segment's surface (its pairing subset).
    const SegmentSurface& s = model.segment(j);
    const Eigen::Vector3f q = P.R[j].transpose() * (data.points[i] - P.t[j]);
    float reach = float(o.gate), d2;
    if (st->prev_label[i] == j && st->prev_model[i] >= 0)
      reach = std::min(reach, Above((q - s.points[st->prev_model[i]]).norm()));
    int m = s.pairing_tree.Nearest(q, reach, &d2);
    if (m >= 0) m = s.pairing[m];
    st->prev_label[i] = j;
    st->prev_model[i] = m;
    if (m < 0) continue;
    const Eigen::Vector3f nm = P.R[j] * s.normals[m];
    if (nm.dot(data.normals[i]) < o.normal_min_dot) continue;
    st->pairs.push_back({j, P.R[j] * s.points[m] + P.t[j], data.points[i], nm, d2});
  }
  for (int j = 0; j < n; ++j) {
    if (st->members[j].empty()) continue;
    const SegmentSurface& s = model.segment(j);
    const std::size_t stride = std::max<std::size_t>(1, (s.samples.size() + o.max_samples - 1) / o.max_samples);
    for (std::size_t q = 0; q < s.samples.size(); q += stride) {
      const int k = s.samples[q];
      const Eigen::Vector3f x = P.R[j] * s.points[k] + P.t[j];
      float d2;
      const int local = st->own[j].Nearest(x, float(o.gate), &d2);
      if (local < 0) continue;
      const int i = st->members[j][local];
      if ((P.R[j] * s.normals[k]).dot(data.normals[i]) < o.normal_min_dot) continue;
      st->pairs.push_back({j, x, data.points[i], data.normals[i], d2});
    }
  }
}

// Trim per segment: each drops its own worst pairs (those near seams that the pose changed), rather
// than the segments with the largest residuals losing all of theirs. Grouped by segment, in their
// order within each (a counting sort: stable, linear).
void TrimPerSegment(int n, double trim_fraction, RefineState* st) {
  std::vector<Pair>& pairs = st->pairs;
  std::vector<int> first(n + 1, 0);
  for (const Pair& pr : pairs) ++first[pr.segment + 1];
  for (int j = 0; j < n; ++j) first[j + 1] += first[j];
  st->grouped.resize(pairs.size());
  for (const Pair& pr : pairs) st->grouped[first[pr.segment]++] = pr;
  pairs.swap(st->grouped);
  std::vector<Pair> kept;
  kept.reserve(pairs.size());
  for (std::size_t a = 0; a < pairs.size();) {
    std::size_t b = a;
    while (b < pairs.size() && pairs[b].segment == pairs[a].segment) ++b;
    const std::size_t count = b - a;
    const std::size_t keep = std::max<std::size_t>(1, std::size_t(std::ceil(trim_fraction * count)));
    std::nth_element(pairs.begin() + a, pairs.begin() + a + (keep - 1), pairs.begin() + b,
                     [](const Pair& x, const Pair& y) { return x.dist2 < y.dist2; });
    kept.insert(kept.end(), pairs.begin() + a, pairs.begin() + a + keep);
    a = b;
  }
  pairs.swap(kept);
}

// Normal equations over all joints (H x = -g, root translation then a rotation per joint), damped
// per joint block. Every Jacobian block of a pair on segment j is linear in the pair's
// u = [x x n; n] (point-to-plane) or in x (point-to-point), so each segment sums a few moments and
// the blocks are assembled once per segment instead of once per pair. *sq: the point-to-plane
// residuals' sum of squares.
void NormalEquations(const RefineOptions& o, const std::vector<std::vector<int>>& chain,
                     const std::vector<Eigen::Vector3d>& centre, const std::vector<Pair>& pairs, Eigen::MatrixXd* H_out,
                     Eigen::VectorXd* g_out, double* sq_out) {
  const int n = int(centre.size());
  const int P = 3 + 3 * n;
  struct Moments {
    Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    double M0 = 0;
    Eigen::Vector3d M1 = Eigen::Vector3d::Zero(), E0 = Eigen::Vector3d::Zero(), E1 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d M2 = Eigen::Matrix3d::Zero();
  };
  std::vector<Moments> mom(n);
  double sq = 0;
  for (const Pair& pr : pairs) {
    const Eigen::Vector3d x = pr.x.cast<double>(), d = pr.d.cast<double>(), nn = pr.n.cast<double>();
    const Eigen::Vector3d e = x - d;
    const double r = e.dot(nn);
    sq += r * r;
    // Cauchy weight: pairs a few robust_scale apart count less (a smooth trim).
    const double w = o.robust_scale > 0 ? 1.0 / (1.0 + e.squaredNorm() / (o.robust_scale * o.robust_scale)) : 1.0;
    Moments& M = mom[pr.segment];
    Eigen::Matrix<double, 6, 1> u;
    u << x.cross(nn), nn;
    M.S.noalias() += w * u * u.transpose();
    M.b += (w * r) * u;
    M.M0 += w;
    M.M1 += w * x;
    M.M2.noalias() += w * x * x.transpose();
    M.E0 += w * e;
    M.E1 += w * x.cross(e);
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(P, P);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(P);
  const double wpp = o.point_to_point_weight;
  for (int j = 0; j < n; ++j) {
    const Moments& M = mom[j];
    if (M.M0 <= 0) continue;
    // Nodes of the chain: -1 = the root's translation, then the rotations of j and its ancestors.
    std::vector<int> nodes{-1};
    nodes.insert(nodes.end(), chain[j].begin(), chain[j].end());
    auto col = [](int node) { return node < 0 ? 0 : 3 + 3 * node; };
    auto B = [&](int node) {
      Eigen::Matrix<double, 3, 6> Bq = Eigen::Matrix<double, 3, 6>::Zero();
      if (node < 0) {
        Bq.rightCols<3>() = Eigen::Matrix3d::Identity();
      } else {
        Bq.leftCols<3>() = Eigen::Matrix3d::Identity();
        Bq.rightCols<3>() = -Skew(centre[node]);
      }
      return Bq;
    };
    for (int q : nodes) {
      const Eigen::Matrix<double, 3, 6> Bq = B(q);
      g.segment<3>(col(q)) += Bq * M.b;
      // Point-to-point gradient: sum of (x - c_q) x e, or of e for the translation.
      g.segment<3>(col(q)) += wpp * (q < 0 ? M.E0 : Eigen::Vector3d(M.E1 - centre[q].cross(M.E0)));
      for (int r : nodes) {
        Eigen::Matrix3d block = Bq * M.S * B(r).transpose();
        if (q < 0 && r < 0) {
          block += wpp * M.M0 * Eigen::Matrix3d::Identity();
        } else if (q < 0 || r < 0) {
          const int k = q < 0 ? r : q;
          const Eigen::Matrix3d T = -Skew(M.M1 - M.M0 * centre[k]);  // sum of -[x - c_k]x
          block += wpp * (q < 0 ? T : Eigen::Matrix3d(T.transpose()));
        } else {
          const Eigen::Vector3d cq = centre[q], cr = centre[r];
          const double dot = M.M2.trace() - M.M1.dot(cr) - cq.dot(M.M1) + M.M0 * cq.dot(cr);
          const Eigen::Matrix3d outer =
              M.M2 - M.M1 * cq.transpose() - cr * M.M1.transpose() + M.M0 * cr * cq.transpose();
          block += wpp * (dot * Eigen::Matrix3d::Identity() - outer);
        }
        H.block<3, 3>(col(q), col(r)) += block;
      }
    }
  }
  // Damping per joint block, so a segment whose twist the data cannot see stays where it is.
  for (int b = 0; b <= n; ++b) {
    const double mean = H.block<3, 3>(3 * b, 3 * b).trace() / 3.0;
    H.block<3, 3>(3 * b, 3 * b).diagonal().array() += o.damping * mean + 1e-9;
  }
  *H_out = std::move(H);
  *g_out = std::move(g);
  *sq_out = sq;
}

// Applies the step x: T_j' = D_root * D_a1 * ... * D_j * T_j, each D_k a rotation about the old
// centre c_k (which keeps every child's centre on its parent). Returns the largest joint turn.
double ApplyStep(const KinematicModel& km, const Eigen::VectorXd& x, const std::vector<Eigen::Vector3d>& centre,
                 std::vector<Eigen::Isometry3d>* wj) {
  const int n = km.JointCount();
  std::vector<Eigen::Isometry3d> M(n);
  double max_angle = 0;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d w = x.segment<3>(3 + 3 * j);
    max_angle = std::max(max_angle, w.norm());
    Eigen::Isometry3d D = RotationAbout(centre[j], w);
    if (j == 0) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = x.head<3>();
      M[0] = T * D;
    } else {
      M[j] = M[km.parent(j)] * D;
    }
  }
  for (int j = 0; j < n; ++j) (*wj)[j] = M[j] * (*wj)[j];
  return max_angle;
}

}  // namespace

RefineResult RefineArticulated(const IcpModel& model, const SparseData& data, const RefineOptions& o,
                               std::vector<Eigen::Isometry3d>* wj) {
  RefineResult result;
  const KinematicModel& km = model.kinematics();
  const int n = km.JointCount();
  if (o.iterations == 0 || data.points.empty()) return result;
  const std::vector<Eigen::Isometry3d> initial = *wj;

  RefineState st;
  st.chain.resize(n);
  for (int j = 0; j < n; ++j)
    for (int k = j; k >= 0; k = km.parent(k)) st.chain[j].push_back(k);
  const int nd = int(data.points.size());
  st.label.resize(nd);
  st.prev_sample.assign(nd, -1);
  st.prev_label.assign(nd, -1);
  st.prev_model.assign(nd, -1);
  st.members.resize(n);
  st.own.resize(n);
  Placements P;
  P.R.resize(n);
  P.t.resize(n);
  for (int it = 0; it < o.iterations; ++it) {
    for (int j = 0; j < n; ++j) {
      P.R[j] = (*wj)[j].linear().cast<float>();
      P.t[j] = (*wj)[j].translation().cast<float>();
    }
    const int budget = it < o.coarse_iterations ? o.coarse_data_points : o.max_data_points;
    const int data_stride = std::max(1, (nd + budget - 1) / budget);
    // Labels move only at the seams from one iteration to the next, so they (and the trees of each
    // label's points) are renewed every label_every iterations, and whenever the data budget changes.
    const bool relabel = it == 0 || data_stride != st.label_stride || it - st.labelled_at >= o.label_every;
    if (relabel) {
      st.label_stride = data_stride;
      st.labelled_at = it;
      Relabel(model, data, o, P, data_stride, &st);
    }
    PairUp(model, data, o, P, data_stride, &st);
    if (int(st.pairs.size()) < o.min_pairs) break;
    if (o.trim_fraction < 1.0) TrimPerSegment(n, o.trim_fraction, &st);
    std::vector<Eigen::Vector3d> centre(n);
    for (int j = 0; j < n; ++j) centre[j] = (*wj)[j].translation();
    Eigen::MatrixXd H;
    Eigen::VectorXd g;
    double sq = 0;
    NormalEquations(o, st.chain, centre, st.pairs, &H, &g, &sq);
    const Eigen::VectorXd x = -H.ldlt().solve(g);
    const double max_angle = ApplyStep(km, x, centre, wj);
    result.iterations = it + 1;
    result.pairs = int(st.pairs.size());
    result.rms = std::sqrt(sq / st.pairs.size());
    if (max_angle < o.converged_angle && x.head<3>().norm() < o.converged_shift) {
      result.converged = true;
      break;
    }
  }
  for (int j = 0; j < n; ++j)
    result.max_correction = std::max(
        result.max_correction, Eigen::AngleAxisd(initial[j].linear().transpose() * (*wj)[j].linear()).angle());
  return result;
}

}  // namespace hullcap
