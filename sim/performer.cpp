#include "sim/performer.h"

#include "common/input_error.h"
#include "sim/body_model.h"
#include "sim/closed_surface.h"
#include "sim/joint_limits.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

namespace hullcap::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int S(SimSegment s) { return int(s); }

constexpr const char* kSegmentNames[kSimSegmentCount] = {
    "Hips",         "Spine",     "Chest",       "Neck",     "Head",         "LeftShoulder", "LeftArm",
    "LeftForeArm",  "LeftHand",  "RightShoulder", "RightArm", "RightForeArm", "RightHand",    "LeftUpLeg",
    "LeftLeg",      "LeftFoot",  "RightUpLeg",  "RightLeg", "RightFoot"};
constexpr int kParents[kSimSegmentCount] = {0, 0, 1, 2, 3, 2, 5, 6, 7, 2, 9, 10, 11, 0, 13, 14, 0, 16, 17};

struct Placement {
  std::array<Eigen::Quaterniond, kSimSegmentCount> R;  // world_from_segment
  std::array<Eigen::Vector3d, kSimSegmentCount> p;     // segment origin, world
};

Placement Forward(const BodyModel& m, const SimPose& pose) {
  Placement x;
  x.R[0] = pose.local_rotation[0].normalized();
  x.p[0] = pose.root_position;
  for (int s = 1; s < kSimSegmentCount; ++s) {
    const int par = kParents[s];
    x.R[s] = (x.R[par] * pose.local_rotation[s]).normalized();
    x.p[s] = x.p[par] + x.R[par] * m.offset[s];
  }
  return x;
}

double Smoothstep(double u) {  // u in [-1, 1] -> [0, 1]
  const double t = std::clamp(0.5 * (u + 1.0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Eigen::Vector3f Bgr(int r, int g, int b) { return Eigen::Vector3f(float(b), float(g), float(r)); }

}  // namespace

const char* SegmentName(SimSegment s) { return kSegmentNames[int(s)]; }
SimSegment SegmentParent(SimSegment s) { return SimSegment(kParents[int(s)]); }

const char* ClothingName(Clothing c) { return c == Clothing::kNavyTrousers ? "navy_trousers" : "default"; }
Clothing ParseClothing(const std::string& name) {
  if (name == "default") return Clothing::kDefault;
  if (name == "navy_trousers" || name == "navy") return Clothing::kNavyTrousers;
  throw InputError("unknown clothing '" + name + "' (use default or navy_trousers)");
}

bool BodyProportions::IsDefault() const {
  for (double f : {upper_arm, forearm, hand, thigh, shank, foot, trunk, neck, head, shoulder_width, hip_width, trunk_depth,
                   limb_girth, torso_girth})
    if (f != 1.0) return false;
  return true;
}

std::string BodyProportions::Check() const {
  const std::pair<const char*, double> fields[] = {
      {"upper_arm", upper_arm}, {"forearm", forearm},       {"hand", hand},           {"thigh", thigh},
      {"shank", shank},         {"foot", foot},             {"trunk", trunk},         {"neck", neck},
      {"head", head},           {"shoulder_width", shoulder_width}, {"hip_width", hip_width},
      {"trunk_depth", trunk_depth}, {"limb_girth", limb_girth}, {"torso_girth", torso_girth}};
  for (const auto& [name, f] : fields)
    if (!(f >= 0.75 && f <= 1.30))
      return std::string("proportions.") + name + " must be between 0.75 and 1.30 (a multiplier of the mean body)";
  return {};
}

std::string PerformerOptions::Check() const {
  if (!(height >= 1.5 && height <= 2.0)) return "height must be between 1.50 and 2.00 metres";
  if (!(build >= 0.0 && build <= 1.0)) return "build must be between 0 (slim) and 1 (heavy)";
  if (!(mesh_cell == 0 || (mesh_cell >= 0.004 && mesh_cell <= 0.02)))
    return "mesh_cell must be 0 (automatic) or between 0.004 and 0.02 metres";
  if (std::string e = proportions.Check(); !e.empty()) return e;
  return {};
}

SimPose::SimPose() { local_rotation.fill(Eigen::Quaterniond::Identity()); }

struct Performer::Impl {
  BodyModel model;
  SimPose bind;
  Placement bind_placement;
  TriangleMesh bind_mesh;  // world, bind pose
  std::vector<std::array<std::uint8_t, 4>> weight_segment;
  std::vector<std::array<float, 4>> weight;
  std::vector<int> label;     // segment of the nearest shape piece
  std::vector<int> dominant;  // segment of the largest skinning weight
  std::vector<Eigen::Vector3f> colour;
  std::vector<int> sole_vertices;  // lowest foot vertices, for floor contact
  double cell = 0.009;
};

namespace {

SimPose MakeBindPose(const BodyModel& m) {
  SimPose pose;
  pose.root_position = m.offset[0];
  const double arm = 40 * kDeg, leg = 7 * kDeg;
  pose.local_rotation[S(SimSegment::kLeftArm)] = ComposeSwingTwist(SimSegment::kLeftArm, 0, -arm, 0);
  pose.local_rotation[S(SimSegment::kRightArm)] = ComposeSwingTwist(SimSegment::kRightArm, 0, arm, 0);
  pose.local_rotation[S(SimSegment::kLeftUpLeg)] = ComposeSwingTwist(SimSegment::kLeftUpLeg, 0, -leg, 0);
  pose.local_rotation[S(SimSegment::kRightUpLeg)] = ComposeSwingTwist(SimSegment::kRightUpLeg, 0, leg, 0);
  // Feet rolled back so the soles stay flat.
  pose.local_rotation[S(SimSegment::kLeftFoot)] = ComposeSwingTwist(SimSegment::kLeftFoot, 0, 0, leg);
  pose.local_rotation[S(SimSegment::kRightFoot)] = ComposeSwingTwist(SimSegment::kRightFoot, 0, 0, -leg);
  return pose;
}

// Pieces moved into the world by a placement.
std::vector<BodyPiece> WorldPieces(const BodyModel& m, const Placement& x) {
  std::vector<BodyPiece> out = m.pieces;
  for (BodyPiece& p : out) {
    const int s = int(p.segment);
    p.a = x.p[s] + x.R[s] * p.a;
    p.b = x.p[s] + x.R[s] * p.b;
    p.squash_axis = x.R[s] * p.squash_axis;
  }
  return out;
}

}  // namespace

Performer::Performer(const PerformerOptions& options) : options_(options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("performer options: " + err);
  auto impl = std::make_shared<Impl>();
  impl->model = MakeBodyModel(options);
  const BodyModel& m = impl->model;
  impl->bind = MakeBindPose(m);
  impl->bind_placement = Forward(m, impl->bind);
  const std::vector<BodyPiece> pieces = WorldPieces(m, impl->bind_placement);

  // Sample the smooth union on a grid around the body.
  // Automatic cell: 9 mm for an average body, growing with the surface area (height squared times
  // girth) so large bodies keep about the same triangle count.
  const double girth = (0.86 + 0.36 * options.build) / (0.86 + 0.36 * 0.4);
  const double cell = options.mesh_cell > 0
                          ? options.mesh_cell
                          : std::max(0.009, 0.009 * (options.height / 1.75) * std::sqrt(girth));
  impl->cell = cell;
  const double margin = m.blend + 2.0 * cell;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
  std::vector<Eigen::Vector3d> plo, phi;
  for (const BodyPiece& p : pieces) {
    const double r = std::max(p.ra, p.rb);
    const Eigen::Vector3d a = p.a.cwiseMin(p.b) - Eigen::Vector3d::Constant(r + margin);
    const Eigen::Vector3d b = p.a.cwiseMax(p.b) + Eigen::Vector3d::Constant(r + margin);
    plo.push_back(a);
    phi.push_back(b);
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(b);
  }
  SampledField field;
  field.spacing = cell;
  // Grid anchored at a multiple of the cell so the sampling does not depend on tiny offsets.
  field.origin = (lo / cell).array().floor().matrix() * cell;
  field.points = (((hi - field.origin) / cell).array().ceil().cast<int>() + 1).matrix();
  const int nx = field.points.x(), ny = field.points.y(), nz = field.points.z();
  field.value.assign(std::size_t(nx) * ny * nz, 1.0f);
  tbb::parallel_for(0, nz, [&](int k) {
    const double z = field.origin.z() + k * cell;
    std::vector<int> active;
    for (int i = 0; i < int(pieces.size()); ++i)
      if (z >= plo[i].z() && z <= phi[i].z()) active.push_back(i);
    for (int j = 0; j < ny; ++j) {
      const double y = field.origin.y() + j * cell;
      for (int i = 0; i < nx; ++i) {
        const Eigen::Vector3d q(field.origin.x() + i * cell, y, z);
        double d = 1.0;
        for (int pi : active) {
          if (q.x() < plo[pi].x() || q.x() > phi[pi].x() || q.y() < plo[pi].y() || q.y() > phi[pi].y()) continue;
          d = SmoothMin(d, pieces[pi].Distance(q), m.blend);
        }
        float v = float(d);
        if (v == 0.0f) v = 1e-7f;  // keep crossings strictly inside grid edges
        field.value[i + std::size_t(nx) * (j + std::size_t(ny) * k)] = v;
      }
    }
  });
  impl->bind_mesh = PolygoniseField(field);
  const TriangleMesh& mesh = impl->bind_mesh;
  const int nv = int(mesh.vertices.size());

  // Labels: the segment of the nearest piece.
  impl->label.assign(nv, 0);
  tbb::parallel_for(0, nv, [&](int v) {
    const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
    double best = 1e9;
    for (const BodyPiece& p : pieces) {
      const double d = p.Distance(x);
      if (d < best) best = d, impl->label[v] = int(p.segment);
    }
  });

  // Skinning weights: a smooth step across each joint's plane, then diffused over the surface.
  const Placement& B = impl->bind_placement;
  std::array<Eigen::Vector3d, kSimSegmentCount> dir;
  for (int s = 0; s < kSimSegmentCount; ++s) dir[s] = (B.R[s] * m.end[s]).normalized();
  // Normal of each joint's blending plane: the bone's direction, except at the ankles, where the
  // foot points forwards but the joint separates along the shin.
  std::array<Eigen::Vector3d, kSimSegmentCount> plane = dir;
  plane[S(SimSegment::kLeftFoot)] = dir[S(SimSegment::kLeftLeg)];
  plane[S(SimSegment::kRightFoot)] = dir[S(SimSegment::kRightLeg)];
  std::array<std::vector<int>, kSimSegmentCount> children;
  for (int s = 1; s < kSimSegmentCount; ++s)
    if (!(kParents[s] == S(SimSegment::kChest) &&
          (s == S(SimSegment::kLeftShoulder) || s == S(SimSegment::kRightShoulder))))
      children[kParents[s]].push_back(s);
  std::vector<float> dense(std::size_t(nv) * kSimSegmentCount, 0.0f);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
    const int s = impl->label[v];
    float* w = &dense[std::size_t(v) * kSimSegmentCount];
    int near_child = -1;
    double near_dist = 1e9, near_t = 0;
    for (int c : children[s]) {
      const double t = (x - B.p[c]).dot(plane[c]);
      const double dist = (x - B.p[c]).norm();
      if (t > -m.joint_blend[c] && dist < near_dist) near_child = c, near_dist = dist, near_t = t;
    }
    if (near_child >= 0) {
      const double wc = Smoothstep(near_t / m.joint_blend[near_child]);
      w[near_child] = float(wc);
      w[s] = float(1.0 - wc);
    } else if (s != 0) {
      const double t = (x - B.p[s]).dot(plane[s]);
      const double ws = Smoothstep(t / m.joint_blend[s]);
      w[s] = float(ws);
      w[kParents[s]] += float(1.0 - ws);
    } else {
      w[s] = 1.0f;
    }
  }
  std::vector<std::vector<int>> neighbours(nv);
  for (const auto& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      neighbours[t[e]].push_back(t[(e + 1) % 3]);
      neighbours[t[(e + 1) % 3]].push_back(t[e]);
    }
  for (auto& n : neighbours) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  std::vector<float> next(dense.size());
  for (int it = 0; it < 6; ++it) {
    tbb::parallel_for(0, nv, [&](int v) {
      float* out = &next[std::size_t(v) * kSimSegmentCount];
      const float* self = &dense[std::size_t(v) * kSimSegmentCount];
      for (int s = 0; s < kSimSegmentCount; ++s) out[s] = 0.5f * self[s];
      const float share = 0.5f / float(std::max<std::size_t>(1, neighbours[v].size()));
      for (int u : neighbours[v]) {
        const float* o = &dense[std::size_t(u) * kSimSegmentCount];
        for (int s = 0; s < kSimSegmentCount; ++s) out[s] += share * o[s];
      }
    });
    dense.swap(next);
  }
  impl->weight.resize(nv);
  impl->weight_segment.resize(nv);
  impl->dominant.resize(nv);
  for (int v = 0; v < nv; ++v) {
    const float* w = &dense[std::size_t(v) * kSimSegmentCount];
    std::array<int, kSimSegmentCount> order;
    for (int s = 0; s < kSimSegmentCount; ++s) order[s] = s;
    std::partial_sort(order.begin(), order.begin() + 4, order.end(),
                      [&](int a, int b) { return w[a] > w[b] || (w[a] == w[b] && a < b); });
    float sum = 0;
    for (int i = 0; i < 4; ++i) sum += w[order[i]];
    for (int i = 0; i < 4; ++i) {
      impl->weight_segment[v][i] = std::uint8_t(order[i]);
      impl->weight[v][i] = w[order[i]] / sum;
    }
    impl->dominant[v] = order[0];
  }

  // Colours from the clothing preset, decided in each vertex's own segment frame.
  const bool navy = options.clothing == Clothing::kNavyTrousers;
  const Eigen::Vector3f shirt = Bgr(226, 221, 206), skin = Bgr(224, 178, 148), hair = Bgr(58, 42, 32),
                        shoes = Bgr(46, 41, 38), trousers = navy ? Bgr(26, 30, 66) : Bgr(124, 124, 122);
  impl->colour.resize(nv);
  const double H = options.height;
  for (int v = 0; v < nv; ++v) {
    const int s = impl->label[v];
    const Eigen::Vector3d local = B.R[s].conjugate() * (mesh.vertices[v].cast<double>() - B.p[s]);
    Eigen::Vector3f c = shirt;
    // The waistband is a level line between shirt and trousers, whatever the nearest piece.
    const double waist = B.p[S(SimSegment::kSpine)].z() + 0.012 * H;
    const bool trunk = s == S(SimSegment::kHips) || s == S(SimSegment::kSpine) || s == S(SimSegment::kChest);
    if (trunk) {
      impl->colour[v] = mesh.vertices[v].z() < waist ? trousers : shirt;
      continue;
    }
    switch (SimSegment(s)) {
      case SimSegment::kLeftUpLeg:
      case SimSegment::kRightUpLeg: c = trousers; break;
      case SimSegment::kLeftLeg:
      case SimSegment::kRightLeg: c = local.z() < m.end[s].z() + 0.02 * H ? shoes : trousers; break;
      case SimSegment::kLeftFoot:
      case SimSegment::kRightFoot: c = shoes; break;
      case SimSegment::kLeftArm:
      case SimSegment::kRightArm: c = local.z() > 0.45 * m.end[s].z() ? shirt : skin; break;
      case SimSegment::kLeftForeArm:
      case SimSegment::kRightForeArm:
      case SimSegment::kLeftHand:
      case SimSegment::kRightHand:
      case SimSegment::kNeck: c = skin; break;
      case SimSegment::kHead: {
        const Eigen::Vector3d hc = m.head_centre;
        const bool top = local.z() > hc.z() + 0.012 * H;
        const bool back = local.y() > hc.y() + 0.012 * H && local.z() > hc.z() - 0.03 * H;
        c = (top || back) ? hair : skin;
        break;
      }
      default: c = shirt;
    }
    impl->colour[v] = c;
  }

  // Sole vertices: foot vertices within 2 cm of the lowest foot point at bind.
  for (int side = 0; side < 2; ++side) {
    const int foot = side == 0 ? S(SimSegment::kLeftFoot) : S(SimSegment::kRightFoot);
    double lowest = 1e9;
    for (int v = 0; v < nv; ++v)
      if (impl->label[v] == foot) lowest = std::min(lowest, double(mesh.vertices[v].z()));
    for (int v = 0; v < nv; ++v)
      if (impl->label[v] == foot && mesh.vertices[v].z() < lowest + 0.02) impl->sole_vertices.push_back(v);
  }
  impl_ = impl;
}

double Performer::BoneLength(SimSegment s) const { return impl_->model.end[int(s)].norm(); }

const std::vector<int>& Performer::VertexSegment() const { return impl_->dominant; }

Eigen::Vector3f Performer::VertexColour(int vertex) const { return impl_->colour.at(vertex); }

const std::vector<Eigen::Vector3i>& Performer::Triangles() const { return impl_->bind_mesh.triangles; }
int Performer::VertexCount() const { return int(impl_->bind_mesh.vertices.size()); }
double Performer::MeshCell() const { return impl_->cell; }

SimPose Performer::BindPose() const {
  SimPose pose = impl_->bind;
  pose.root_position.z() -= SoleHeight(pose);
  return pose;
}

SimPose Performer::RestPose() const {
  SimPose pose;
  pose.root_position = impl_->model.offset[0];
  pose.root_position.z() -= SoleHeight(pose);
  return pose;
}

namespace {
using SkinTransforms = std::array<Eigen::Matrix<float, 3, 4>, kSimSegmentCount>;

// Linear-blend skinning transforms: posed world_from_segment times the bind pose's inverse.
SkinTransforms MakeSkinTransforms(const Placement& posed, const Placement& bind) {
  SkinTransforms A;
  for (int s = 0; s < kSimSegmentCount; ++s) {
    const Eigen::Matrix3d R = (posed.R[s] * bind.R[s].conjugate()).toRotationMatrix();
    const Eigen::Vector3d t = posed.p[s] - R * bind.p[s];
    A[s].leftCols<3>() = R.cast<float>();
    A[s].col(3) = t.cast<float>();
  }
  return A;
}
}  // namespace

Eigen::Vector3f Performer::SkinVertex(const void* transforms, int v) const {
  const Impl& I = *impl_;
  const SkinTransforms& A = *static_cast<const SkinTransforms*>(transforms);
  const Eigen::Vector4f h(I.bind_mesh.vertices[v].x(), I.bind_mesh.vertices[v].y(), I.bind_mesh.vertices[v].z(), 1.0f);
  Eigen::Vector3f p = Eigen::Vector3f::Zero();
  for (int i = 0; i < 4; ++i) {
    const float w = I.weight[v][i];
    if (w > 0.0f) p += w * (A[I.weight_segment[v][i]] * h);
  }
  return p;
}

TriangleMesh Performer::PosedMesh(const SimPose& pose) const {
  const Impl& I = *impl_;
  const SkinTransforms A = MakeSkinTransforms(Forward(I.model, pose), I.bind_placement);
  TriangleMesh out;
  out.triangles = I.bind_mesh.triangles;
  const int nv = int(I.bind_mesh.vertices.size());
  out.vertices.resize(nv);
  auto body = [&](int begin, int end) {
    for (int v = begin; v < end; ++v) out.vertices[v] = SkinVertex(&A, v);
  };
  if (nv > 20000) {
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 8192),
                      [&](const tbb::blocked_range<int>& r) { body(r.begin(), r.end()); });
  } else {
    body(0, nv);
  }
  return out;
}

PoseTruth Performer::Truth(const SimPose& pose) const {
  const BodyModel& m = impl_->model;
  const Placement x = Forward(m, pose);
  PoseTruth t;
  for (int s = 0; s < kSimSegmentCount; ++s) {
    t.joint_position[s] = x.p[s];
    t.segment_rotation[s] = x.R[s];
    t.segment_end[s] = x.p[s] + x.R[s] * m.end[s];
  }
  const int head = S(SimSegment::kHead);
  t.head_centre = x.p[head] + x.R[head] * m.head_centre;
  t.head_top = x.p[head] + x.R[head] * m.head_top;
  return t;
}

double Performer::SoleHeight(const SimPose& pose) const {
  const Impl& I = *impl_;
  const SkinTransforms A = MakeSkinTransforms(Forward(I.model, pose), I.bind_placement);
  double lowest = 1e9;
  for (int v : I.sole_vertices) lowest = std::min(lowest, double(SkinVertex(&A, v).z()));
  return lowest;
}

}  // namespace hullcap::sim
