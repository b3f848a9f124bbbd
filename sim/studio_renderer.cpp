#include "sim/studio_renderer.h"

#include "common/input_error.h"
#include "sim/counter_rng.h"
#include "sim/studio_background.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace hullcap::sim {

const char* ShadowStyleName(ShadowStyle style) { return style == ShadowStyle::kHard ? "hard" : "soft"; }

ShadowStyle ParseShadowStyle(const std::string& name) {
  if (name == "soft") return ShadowStyle::kSoft;
  if (name == "hard") return ShadowStyle::kHard;
  throw InputError("unknown shadow style '" + name + "' (soft or hard)");
}

std::string StudioOptions::Check() const {
  if (!(noise_sigma >= 0 && noise_sigma <= 50)) return "noise_sigma must be between 0 and 50 (8-bit levels)";
  if (motion_blur_samples < 0 || motion_blur_samples > 64) return "motion_blur_samples must be between 0 and 64";
  if (!(shutter > 0 && shutter <= 1)) return "shutter must be in (0, 1] (fraction of the frame interval)";
  if (!(lens_blur_sigma >= 0 && lens_blur_sigma <= 5)) return "lens_blur_sigma must be between 0 and 5 pixels";
  if (shadows != ShadowStyle::kSoft && shadows != ShadowStyle::kHard) return "shadows must be soft or hard";
  if (!(light_gradient >= 0 && light_gradient <= 2))
    return "light_gradient must be between 0 and 2 (1 = the default studio; more clips the blue)";
  return {};
}

// Per camera, computed once on first use: the undistorted normalised coordinate of every pixel
// centre (the exact inverse of the lens model) and the empty studio without noise.
struct StudioRenderer::CameraCache {
  std::vector<float> normalized;  // x, y per pixel, row-major
  cv::Mat background;             // CV_16UC3 BGR in 1/64 of an 8-bit level
};
constexpr float kBackgroundScale = 64.0f;

// One posed body, shared by all cameras of a frameset.
struct StudioRenderer::Scene {
  TriangleMesh mesh;
  std::vector<Eigen::Vector3f> normals;  // per vertex, unit
  const Performer* performer = nullptr;
  struct Blob {
    Eigen::Vector2d mean;
    Eigen::Matrix2d inverse_cov;
    double strength;
    double reach;  // metres, 3 sigma of the widest axis
  };
  std::vector<Blob> shadow;  // soft shadows
  // Hard shadows: the floor's brightness factor (1 = lit) on a raster of the floor plane.
  struct FloorShade {
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // world x, y of cell (0, 0)'s centre, metres
    double cell = 0;                                   // metres
    cv::Mat factor;                                    // CV_32FC1, row = y, column = x; empty = none
  } floor_shade;
};

namespace {

constexpr float kMinDepth = 0.05f;  // metres; triangles nearer a camera than this are not drawn

StudioRenderer::Scene MakeScene(const Performer& performer, const SimPose& pose, const StudioOptions& options);

}  // namespace

StudioRenderer::StudioRenderer(const Rig& rig, const StudioOptions& options)
    : rig_(rig), options_(options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("studio options: " + err);
  if (rig.cameras.empty()) throw InputError("studio renderer: the rig has no cameras");
  caches_ = std::make_shared<std::vector<std::unique_ptr<CameraCache>>>(rig.cameras.size());
  cache_once_ = std::make_shared<std::vector<std::once_flag>>(rig.cameras.size());
}

namespace {

// Camera::PixelToNormalized's Gauss-Newton iteration, started from a neighbouring pixel's solution:
// the same root to ~1e-15, in two or three steps instead of many.
Eigen::Vector2d Undistort(const Camera& cam, const Eigen::Vector2d& uv, Eigen::Vector2d x0) {
  const double yd = (uv.y() - cam.K(1, 2)) / cam.K(1, 1);
  const double xd = (uv.x() - cam.K(0, 2) - cam.K(0, 1) * yd) / cam.K(0, 0);
  if (!cam.HasDistortion()) return {xd, yd};
  const double k1 = cam.dist[0], k2 = cam.dist[1], p1 = cam.dist[2], p2 = cam.dist[3], k3 = cam.dist[4];
  double x = x0.x(), y = x0.y();
  for (int it = 0; it < 30; ++it) {
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
    const double fx = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) - xd;
    const double fy = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y - yd;
    const double j00 = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
    const double j01 = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
    const double j11 = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
    const double det = j00 * j11 - j01 * j01;
    if (std::abs(det) < 1e-15) return cam.PixelToNormalized(uv);
    const double dx = (j11 * fx - j01 * fy) / det, dy = (-j01 * fx + j00 * fy) / det;
    x -= dx;
    y -= dy;
    if (dx * dx + dy * dy < 1e-28) break;
  }
  return {x, y};
}

}  // namespace

const StudioRenderer::CameraCache& StudioRenderer::Cache(int camera) const {
  std::call_once((*cache_once_)[camera], [&] {
    const Camera& cam = rig_.cameras[camera];
    auto cache = std::make_unique<CameraCache>();
    const int W = cam.width, H = cam.height;
    cache->normalized.resize(std::size_t(2) * W * H);
    cache->background.create(H, W, CV_16UC3);
    const StudioGeometry studio = StudioGeometry::For(rig_);
    const Eigen::Vector3d C = cam.Centre();
    const Eigen::Matrix3d Rt = cam.cam_from_world_R.transpose();
    const double half_diag2 = 0.25 * (double(W) * W + double(H) * H);
    const bool uneven = options_.uneven_lighting;
    const double gradient = options_.light_gradient;
    tbb::parallel_for(0, H, [&](int v) {
      std::uint16_t* bg = cache->background.ptr<std::uint16_t>(v);
      Eigen::Vector2d guess = cam.PixelToNormalized(Eigen::Vector2d(0, v));
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector2d xn = Undistort(cam, Eigen::Vector2d(u, v), guess);
        guess = xn;
        cache->normalized[2 * (std::size_t(v) * W + u)] = float(xn.x());
        cache->normalized[2 * (std::size_t(v) * W + u) + 1] = float(xn.y());
        const Eigen::Vector3d dir = (Rt * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
        Eigen::Vector3f c = StudioColour(studio, C, dir, uneven, gradient);
        if (uneven) {
          const double du = u - cam.cx(), dv = v - cam.cy();
          c *= float(1.0 - 0.22 * (du * du + dv * dv) / half_diag2);  // vignetting
        }
        for (int ch = 0; ch < 3; ++ch)
          bg[3 * u + ch] = std::uint16_t(std::lround(std::clamp(c[ch], 0.0f, 255.0f) * kBackgroundScale));
      }
    });
    (*caches_)[camera] = std::move(cache);
  });
  return *(*caches_)[camera];
}

namespace {

// Hard shadows (ShadowStyle::kHard). Lights as world directions towards the light; `darkening` is
// the fraction of the floor's light that the light's shadow takes away.
struct ShadowLight {
  Eigen::Vector3d towards;
  double darkening;
};
constexpr double kShadowCell = 0.003;         // metres, the floor raster's cell
constexpr double kContactDarkening = 0.6;     // under the feet, as from an overhead key light
constexpr double kContactMargin = 0.04;       // metres of dark floor beyond each footprint
constexpr double kContactFade = 0.05;         // metres of a foot's lift that fade its footprint to 1/e
constexpr int kContactPenumbraCells = 3;      // footprint edge: a box ramp 9 mm wide
constexpr int kCastPenumbraCells = 5;         // cast shadow edge: a box ramp 15 mm wide
constexpr double kDarkestFloor = 0.25;        // shadows overlapping: never more than 75 % darker
const Eigen::Vector3d kOverhead = Eigen::Vector3d(0.04, 0.03, 1.0).normalized();

std::vector<ShadowLight> CastLights() {
  // The key light that shades the body (kKey below, 50 % darker) and a second key light from the
  // other side (40 % darker): where both shadows meet the floor is 70 % darker.
  return {{Eigen::Vector3d(0.35, -0.55, 0.76).normalized(), 0.5}, {Eigen::Vector3d(-0.55, -0.30, 0.78).normalized(), 0.4}};
}

// Floor point (x, y) where the ray from X towards the light leaves the floor: X projected along it.
Eigen::Vector2d AlongLight(const Eigen::Vector3f& X, const Eigen::Vector3d& towards) {
  const Eigen::Vector3d p = X.cast<double>();
  return p.head<2>() - (p.z() / towards.z()) * towards.head<2>();
}

// Sets the cells whose centres lie inside the floor triangle (a, b, c) to at least `value`.
void FillFloorTriangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Eigen::Vector2d& origin, double cell, float value, cv::Mat* raster) {
  const Eigen::Vector2d pa = (a - origin) / cell, pb = (b - origin) / cell, pc = (c - origin) / cell;
  const double area2 = (pb.x() - pa.x()) * (pc.y() - pa.y()) - (pc.x() - pa.x()) * (pb.y() - pa.y());
  if (area2 == 0.0) return;
  const double sign = area2 > 0 ? 1.0 : -1.0;  // projections of a closed surface come in both turns
  const int x0 = std::max(0, int(std::ceil(std::min({pa.x(), pb.x(), pc.x()}))));
  const int x1 = std::min(raster->cols - 1, int(std::floor(std::max({pa.x(), pb.x(), pc.x()}))));
  const int y0 = std::max(0, int(std::ceil(std::min({pa.y(), pb.y(), pc.y()}))));
  const int y1 = std::min(raster->rows - 1, int(std::floor(std::max({pa.y(), pb.y(), pc.y()}))));
  const auto edge = [sign](const Eigen::Vector2d& p, const Eigen::Vector2d& q, double x, double y) {
    return sign * ((q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x()));
  };
  for (int y = y0; y <= y1; ++y) {
    float* row = raster->ptr<float>(y);
    for (int x = x0; x <= x1; ++x)
      if (edge(pa, pb, x, y) >= 0 && edge(pb, pc, x, y) >= 0 && edge(pc, pa, x, y) >= 0) row[x] = std::max(row[x], value);
  }
}

// Box ramp `cells` wide (odd) across a raster's edges.
void Penumbra(int cells, cv::Mat* raster) {
  if (cells > 1) cv::blur(*raster, *raster, cv::Size(cells, cells), cv::Point(-1, -1), cv::BORDER_CONSTANT);
}

StudioRenderer::Scene::FloorShade MakeHardShadows(const Performer& performer, const TriangleMesh& mesh) {
  const auto& V = mesh.vertices;
  const auto& seg = performer.VertexSegment();
  const std::vector<ShadowLight> lights = CastLights();
  // Raster bounds: every vertex along every light, and the feet straight down.
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  const auto grow = [&](const Eigen::Vector2d& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); };
  for (const auto& X : V) {
    for (const ShadowLight& l : lights) grow(AlongLight(X, l.towards));
    grow(AlongLight(X, kOverhead));
  }
  StudioRenderer::Scene::FloorShade f;
  if (V.empty()) return f;
  const double pad = kContactMargin + (std::max(kContactPenumbraCells, kCastPenumbraCells) + 4) * kShadowCell;
  lo -= Eigen::Vector2d::Constant(pad), hi += Eigen::Vector2d::Constant(pad);
  f.cell = kShadowCell;
  f.origin = lo;
  const int cols = int(std::ceil((hi.x() - lo.x()) / f.cell)) + 1, rows = int(std::ceil((hi.y() - lo.y()) / f.cell)) + 1;
  f.factor = cv::Mat(rows, cols, CV_32FC1, cv::Scalar(1.0f));
  std::vector<Eigen::Vector2d> p(V.size());
  // Cast shadows: the posed skin projected onto the floor along each light.
  for (const ShadowLight& l : lights) {
    for (std::size_t v = 0; v < V.size(); ++v) p[v] = AlongLight(V[v], l.towards);
    cv::Mat cover(rows, cols, CV_32FC1, cv::Scalar(0.0f));
    for (const auto& t : mesh.triangles) FillFloorTriangle(p[t[0]], p[t[1]], p[t[2]], f.origin, f.cell, 1.0f, &cover);
    Penumbra(kCastPenumbraCells, &cover);
    f.factor = f.factor.mul(1.0 - l.darkening * cover);
  }
  // Contact: each foot's footprint straight down, widened by the margin, fading as the foot lifts.
  cv::Mat contact(rows, cols, CV_32FC1, cv::Scalar(0.0f));
  for (std::size_t v = 0; v < V.size(); ++v) p[v] = AlongLight(V[v], kOverhead);
  for (SimSegment foot : {SimSegment::kLeftFoot, SimSegment::kRightFoot}) {
    double lowest = 1e9;
    for (std::size_t v = 0; v < V.size(); ++v)
      if (seg[v] == int(foot)) lowest = std::min(lowest, double(V[v].z()));
    if (lowest > 1e8) continue;
    const float strength = float(std::exp(-std::max(0.0, lowest) / kContactFade));
    for (const auto& t : mesh.triangles)
      if (seg[t[0]] == int(foot) && seg[t[1]] == int(foot) && seg[t[2]] == int(foot))
        FillFloorTriangle(p[t[0]], p[t[1]], p[t[2]], f.origin, f.cell, strength, &contact);
  }
  const int r = int(std::lround(kContactMargin / f.cell));
  cv::dilate(contact, contact, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  Penumbra(kContactPenumbraCells, &contact);
  f.factor = f.factor.mul(1.0 - kContactDarkening * contact);
  f.factor = cv::max(f.factor, kDarkestFloor);
  return f;
}

StudioRenderer::Scene MakeScene(const Performer& performer, const SimPose& pose, const StudioOptions& options) {
  const bool contact_shadow = options.contact_shadow;
  StudioRenderer::Scene s;
  s.performer = &performer;
  s.mesh = performer.PosedMesh(pose);
  const auto& V = s.mesh.vertices;
  s.normals.assign(V.size(), Eigen::Vector3f::Zero());
  for (const auto& t : s.mesh.triangles) {
    const Eigen::Vector3f n = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);  // area weighted
    for (int e = 0; e < 3; ++e) s.normals[t[e]] += n;
  }
  for (auto& n : s.normals) {
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitZ();
  }
  if (!contact_shadow) return s;
  if (options.shadows == ShadowStyle::kHard) {
    s.floor_shade = MakeHardShadows(performer, s.mesh);
    return s;
  }
  // Soft contact shadow: an elliptical Gaussian under each foot's footprint, fading as the foot
  // lifts, and a wide faint one under the whole body (ambient occlusion of the floor).
  const auto& seg = performer.VertexSegment();
  for (SimSegment foot : {SimSegment::kLeftFoot, SimSegment::kRightFoot}) {
    double lowest = 1e9;
    for (std::size_t v = 0; v < V.size(); ++v)
      if (seg[v] == int(foot)) lowest = std::min(lowest, double(V[v].z()));
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    int n = 0;
    for (std::size_t v = 0; v < V.size(); ++v)
      if (seg[v] == int(foot) && V[v].z() < lowest + 0.04) mean += V[v].head<2>().cast<double>(), ++n;
    if (n == 0) continue;
    mean /= n;
    for (std::size_t v = 0; v < V.size(); ++v)
      if (seg[v] == int(foot) && V[v].z() < lowest + 0.04) {
        const Eigen::Vector2d d = V[v].head<2>().cast<double>() - mean;
        cov += d * d.transpose();
      }
    cov /= n;
    const double lift = std::max(0.0, lowest);
    cov += Eigen::Matrix2d::Identity() * (0.015 * 0.015 + 0.5 * lift * lift);
    StudioRenderer::Scene::Blob b;
    b.mean = mean;
    b.inverse_cov = cov.inverse();
    b.strength = 0.55 * std::exp(-lift / 0.06);
    b.reach = 3.0 * std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues().maxCoeff());
    s.shadow.push_back(b);
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& v : V) centre += v.head<2>().cast<double>();
  centre /= double(std::max<std::size_t>(1, V.size()));
  StudioRenderer::Scene::Blob body;
  body.mean = centre;
  body.inverse_cov = Eigen::Matrix2d::Identity() / (0.28 * 0.28);
  body.strength = 0.12;
  body.reach = 3 * 0.28;
  s.shadow.push_back(body);
  return s;
}

struct Projected {
  std::vector<float> xn, yn, iz, u, v;
  std::vector<std::uint8_t> ok;
};

Projected Project(const Camera& cam, const TriangleMesh& mesh) {
  Projected p;
  const std::size_t n = mesh.vertices.size();
  p.xn.resize(n), p.yn.resize(n), p.iz.resize(n), p.u.resize(n), p.v.resize(n), p.ok.resize(n);
  const Eigen::Matrix3d R = cam.cam_from_world_R;
  const Eigen::Vector3d t = cam.cam_from_world_t;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xc = R * mesh.vertices[i].cast<double>() + t;
    p.ok[i] = xc.z() > kMinDepth;
    if (!p.ok[i]) continue;
    const double x = xc.x() / xc.z(), y = xc.y() / xc.z();
    p.xn[i] = float(x);
    p.yn[i] = float(y);
    p.iz[i] = float(1.0 / xc.z());
    const Eigen::Vector2d uv = cam.NormalizedToPixel({x, y});
    p.u[i] = float(uv.x());
    p.v[i] = float(uv.y());
  }
  return p;
}

// Z-buffered rasterisation in normalised image coordinates: a pixel belongs to a triangle when its
// centre's undistorted coordinate lies inside the (straight-edged) projected triangle. Buffers
// cover `area` (image pixels) only; id is -1 where no triangle covers the pixel centre.
void Rasterise(const Camera& cam, const std::vector<float>& normalized, const TriangleMesh& mesh, const Projected& p,
               const cv::Rect& area, std::vector<float>* depth, std::vector<int>* id) {
  const int W = cam.width, AW = area.width;
  depth->assign(std::size_t(area.area()), 0.0f);  // 1/z, 0 = nothing
  id->assign(std::size_t(area.area()), -1);
  const int ax0 = area.x, ay0 = area.y, ax1 = area.x + area.width - 1, ay1 = area.y + area.height - 1;
  for (int ti = 0; ti < int(mesh.triangles.size()); ++ti) {
    const auto& t = mesh.triangles[ti];
    const int a = t[0], b = t[1], c = t[2];
    if (!p.ok[a] || !p.ok[b] || !p.ok[c]) continue;
    const float x0 = p.xn[a], y0 = p.yn[a], x1 = p.xn[b], y1 = p.yn[b], x2 = p.xn[c], y2 = p.yn[c];
    const float area2 = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (!(area2 < 0.0f)) continue;  // back-facing or edge-on: a closed surface's front faces cover it
    const float fu0 = std::min({p.u[a], p.u[b], p.u[c]}), fu1 = std::max({p.u[a], p.u[b], p.u[c]});
    const float fv0 = std::min({p.v[a], p.v[b], p.v[c]}), fv1 = std::max({p.v[a], p.v[b], p.v[c]});
    // One pixel of padding covers the lens's bending of the edges within a triangle's extent.
    const int u0 = std::max(ax0, int(std::floor(fu0)) - 1), u1 = std::min(ax1, int(std::ceil(fu1)) + 1);
    const int v0 = std::max(ay0, int(std::floor(fv0)) - 1), v1 = std::min(ay1, int(std::ceil(fv1)) + 1);
    if (u0 > u1 || v0 > v1) continue;
    const float inv = 1.0f / area2;
    const float iz0 = p.iz[a] * inv, iz1 = p.iz[b] * inv, iz2 = p.iz[c] * inv;
    for (int v = v0; v <= v1; ++v) {
      const float* nrm = &normalized[2 * (std::size_t(v) * W)];
      float* drow = &(*depth)[std::size_t(v - ay0) * AW - ax0];
      int* irow = &(*id)[std::size_t(v - ay0) * AW - ax0];
      for (int u = u0; u <= u1; ++u) {
        const float x = nrm[2 * u], y = nrm[2 * u + 1];
        // Edge functions, all <= 0 inside for this (clockwise in x-right/y-down) orientation.
        const float w0 = (x2 - x1) * (y - y1) - (y2 - y1) * (x - x1);
        const float w1 = (x0 - x2) * (y - y2) - (y0 - y2) * (x - x2);
        const float w2 = (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0);
        if (w0 > 0.0f || w1 > 0.0f || w2 > 0.0f) continue;
        const float iz = w0 * iz0 + w1 * iz1 + w2 * iz2;
        if (iz > drow[u]) {
          drow[u] = iz;
          irow[u] = ti;
        }
      }
    }
  }
}

// Lights (world directions towards the light) and levels.
const Eigen::Vector3f kKey = Eigen::Vector3f(0.35f, -0.55f, 0.76f).normalized();
const Eigen::Vector3f kFill = Eigen::Vector3f(-0.5f, 0.6f, 0.3f).normalized();

// Colours the body pixels of `work` (roi-sized, BGR float) from the id buffer (roi-sized).
void Shade(const Camera& cam, const std::vector<float>& normalized, const StudioRenderer::Scene& scene,
           const Projected& p, const std::vector<int>& id, const cv::Rect& roi, bool spill, const cv::Mat& background,
           cv::Mat* work) {
  const int W = cam.width;
  const Eigen::Vector3f C = cam.Centre().cast<float>();
  cv::Mat dist;
  if (spill) {
    cv::Mat body(roi.height + 2, roi.width + 2, CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < roi.height; ++v)
      for (int u = 0; u < roi.width; ++u)
        body.at<std::uint8_t>(v + 1, u + 1) = id[std::size_t(v) * roi.width + u] >= 0 ? 255 : 0;
    cv::distanceTransform(body, dist, cv::DIST_L2, 3);
  }
  for (int v = 0; v < roi.height; ++v) {
    float* out = work->ptr<float>(v);
    for (int u = 0; u < roi.width; ++u) {
      const int ti = id[std::size_t(v) * roi.width + u];
      if (ti < 0) continue;
      const std::size_t pix = std::size_t(v + roi.y) * W + u + roi.x;
      const auto& t = scene.mesh.triangles[ti];
      const int a = t[0], b = t[1], c = t[2];
      const float x = normalized[2 * pix], y = normalized[2 * pix + 1];
      const float x0 = p.xn[a], y0 = p.yn[a], x1 = p.xn[b], y1 = p.yn[b], x2 = p.xn[c], y2 = p.yn[c];
      // Perspective-correct barycentric weights.
      float l0 = ((x2 - x1) * (y - y1) - (y2 - y1) * (x - x1)) * p.iz[a];
      float l1 = ((x0 - x2) * (y - y2) - (y0 - y2) * (x - x2)) * p.iz[b];
      float l2 = ((x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)) * p.iz[c];
      const float sum = l0 + l1 + l2;
      if (sum != 0.0f) l0 /= sum, l1 /= sum, l2 /= sum;
      const Eigen::Vector3f n = (l0 * scene.normals[a] + l1 * scene.normals[b] + l2 * scene.normals[c]).normalized();
      const Eigen::Vector3f albedo = l0 * scene.performer->VertexColour(a) + l1 * scene.performer->VertexColour(b) +
                                     l2 * scene.performer->VertexColour(c);
      const float light = 0.38f + 0.62f * std::max(0.0f, n.dot(kKey)) + 0.18f * std::max(0.0f, n.dot(kFill));
      Eigen::Vector3f col = albedo * light;
      if (spill) {
        // Blue light bounced from the screen: strongest at the outline and on grazing surfaces.
        const Eigen::Vector3f X = l0 * scene.mesh.vertices[a] + l1 * scene.mesh.vertices[b] + l2 * scene.mesh.vertices[c];
        const Eigen::Vector3f view = (C - X).normalized();
        const float rim = 1.0f - std::abs(n.dot(view));
        const float d = dist.at<float>(v + 1, u + 1);
        const float s = std::min(0.45f, 0.28f * std::exp(-(d - 1.0f) / 1.5f) + 0.12f * rim * rim * rim);
        const std::uint16_t* bg = background.ptr<std::uint16_t>(v + roi.y) + 3 * (u + roi.x);
        const Eigen::Vector3f screen(bg[0], bg[1], bg[2]);
        col = (1.0f - s) * col + (s / kBackgroundScale) * screen;
      }
      out[3 * u] = col.x();
      out[3 * u + 1] = col.y();
      out[3 * u + 2] = col.z();
    }
  }
}

// The hard shadows' brightness factor at a floor point (bilinear; 1 off the raster).
float FloorFactor(const StudioRenderer::Scene::FloorShade& f, const Eigen::Vector2d& xy) {
  const double gx = (xy.x() - f.origin.x()) / f.cell, gy = (xy.y() - f.origin.y()) / f.cell;
  if (!(gx >= 0 && gy >= 0 && gx < f.factor.cols - 1 && gy < f.factor.rows - 1)) return 1.0f;
  const int x = int(gx), y = int(gy);
  const float ax = float(gx - x), ay = float(gy - y);
  const float* r0 = f.factor.ptr<float>(y) + x;
  const float* r1 = f.factor.ptr<float>(y + 1) + x;
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}

void ApplyShadow(const Camera& cam, const std::vector<float>& normalized, const StudioRenderer::Scene& scene,
                 const StudioGeometry& studio, const cv::Rect& roi, const cv::Rect& shadow, cv::Mat* work) {
  const Eigen::Vector3d C = cam.Centre();
  const Eigen::Matrix3d Rt = cam.cam_from_world_R.transpose();
  const cv::Rect area = shadow & roi;
  for (int v = area.y; v < area.y + area.height; ++v) {
    float* out = work->ptr<float>(v - roi.y);
    for (int u = area.x; u < area.x + area.width; ++u) {
      const std::size_t pix = std::size_t(v) * cam.width + u;
      const Eigen::Vector3d dir = Rt * Eigen::Vector3d(normalized[2 * pix], normalized[2 * pix + 1], 1.0);
      Eigen::Vector3d hit;
      if (!FloorHit(studio, C, dir, &hit)) continue;
      if (!scene.floor_shade.factor.empty()) {
        const float f = FloorFactor(scene.floor_shade, hit.head<2>());
        float* o = out + 3 * (u - roi.x);
        o[0] *= f, o[1] *= f, o[2] *= f;
        continue;
      }
      double shade = 0;
      for (const auto& b : scene.shadow) {
        const Eigen::Vector2d d = hit.head<2>() - b.mean;
        if (d.squaredNorm() > b.reach * b.reach) continue;
        shade += b.strength * std::exp(-0.5 * d.dot(b.inverse_cov * d));
      }
      if (shade <= 0) continue;
      const float f = float(1.0 - std::min(0.8, shade));
      float* o = out + 3 * (u - roi.x);
      o[0] *= f, o[1] *= f, o[2] *= f;
    }
  }
}

// Pixel bounds of the floor area the shadow blobs can darken.
cv::Rect ShadowBounds(const Camera& cam, const StudioRenderer::Scene& scene) {
  double umin = 1e9, vmin = 1e9, umax = -1e9, vmax = -1e9;
  bool any = false;
  const auto& fs = scene.floor_shade;
  if (!fs.factor.empty()) {
    // The raster's outline, 16 points a side (the lens bends straight edges).
    const double w = fs.cell * (fs.factor.cols - 1), h = fs.cell * (fs.factor.rows - 1);
    for (int side = 0; side < 4; ++side)
      for (int i = 0; i < 16; ++i) {
        const double t = i / 16.0;
        const double x = side == 0 ? t * w : side == 1 ? w : side == 2 ? (1 - t) * w : 0.0;
        const double y = side == 0 ? 0.0 : side == 1 ? t * h : side == 2 ? h : (1 - t) * h;
        Eigen::Vector2d uv;
        if (!cam.Project(Eigen::Vector3d(fs.origin.x() + x, fs.origin.y() + y, 0.0), &uv))
          return cv::Rect(0, 0, cam.width, cam.height);
        umin = std::min(umin, uv.x()), umax = std::max(umax, uv.x()), vmin = std::min(vmin, uv.y()),
        vmax = std::max(vmax, uv.y());
        any = true;
      }
  }
  for (const auto& b : scene.shadow)
    for (int i = 0; i < 16; ++i) {
      const double a = 2 * 3.14159265358979323846 * i / 16;
      const Eigen::Vector3d q(b.mean.x() + b.reach * 1.1 * std::cos(a), b.mean.y() + b.reach * 1.1 * std::sin(a), 0.0);
      Eigen::Vector2d uv;
      if (!cam.Project(q, &uv)) return cv::Rect(0, 0, cam.width, cam.height);
      umin = std::min(umin, uv.x()), umax = std::max(umax, uv.x()), vmin = std::min(vmin, uv.y()),
      vmax = std::max(vmax, uv.y());
      any = true;
    }
  if (!any) return cv::Rect();
  const int u0 = std::max(0, int(std::floor(umin)) - 2), u1 = std::min(cam.width - 1, int(std::ceil(umax)) + 2);
  const int v0 = std::max(0, int(std::floor(vmin)) - 2), v1 = std::min(cam.height - 1, int(std::ceil(vmax)) + 2);
  if (u0 > u1 || v0 > v1) return cv::Rect();
  return cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1);
}

// Adds sensor noise and quantises: noise depends only on (key, pixel), never on evaluation order.
// Pixels inside `roi` come from `work` (float BGR), the rest from the background.
void Quantise(const cv::Mat& background, const cv::Mat& work, const cv::Rect& roi, double sigma, std::uint64_t key,
              cv::Mat* out) {
  const float* table = GaussianTable();
  const int W = background.cols, H = background.rows;
  out->create(H, W, CV_8UC3);
  // Read noise plus a little shot noise that grows with the signal: sigma per 8-bit level.
  std::array<float, 256> level_sigma;
  for (int l = 0; l < 256; ++l) level_sigma[l] = float(sigma * std::sqrt(0.4 + 0.6 * l / 128.0));
  const bool noisy = sigma > 0;
  const float to_level = 1.0f / kBackgroundScale;
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      const std::uint16_t* bg = background.ptr<std::uint16_t>(v);
      const bool in_rows = v >= roi.y && v < roi.y + roi.height;
      const float* wk = in_rows ? work.ptr<float>(v - roi.y) : nullptr;
      std::uint8_t* o = out->ptr<std::uint8_t>(v);
      for (int u = 0; u < W; ++u) {
        const bool in_roi = in_rows && u >= roi.x && u < roi.x + roi.width;
        const std::uint64_t h = noisy ? Hash64(key, std::uint64_t(v) * W + u) : 0;
        for (int ch = 0; ch < 3; ++ch) {
          float x = in_roi ? wk[3 * (u - roi.x) + ch] : bg[3 * u + ch] * to_level;
          if (noisy) x += level_sigma[std::clamp(int(x), 0, 255)] * table[(h >> (16 * ch)) & 0xffff];
          o[3 * u + ch] = std::uint8_t(std::clamp(int(x + 0.5f), 0, 255));
        }
      }
    }
  });
}

}  // namespace

RenderedView StudioRenderer::RenderScenes(int camera, const std::vector<Scene>& scenes, std::uint64_t noise_seed) const {
  const Camera& cam = rig_.cameras.at(camera);
  const CameraCache& cache = Cache(camera);
  const StudioGeometry studio = StudioGeometry::For(rig_);
  RenderedView view;
  const int W = cam.width, H = cam.height;
  // Project once per scene; the region of interest is everything the body or its shadow touches.
  std::vector<Projected> projected;
  std::vector<cv::Rect> shadow;
  cv::Rect roi;
  for (const Scene& s : scenes) {
    projected.push_back(Project(cam, s.mesh));
    const Projected& p = projected.back();
    float u0 = 1e9f, v0 = 1e9f, u1 = -1e9f, v1 = -1e9f;
    for (std::size_t i = 0; i < p.ok.size(); ++i)
      if (p.ok[i]) u0 = std::min(u0, p.u[i]), u1 = std::max(u1, p.u[i]), v0 = std::min(v0, p.v[i]), v1 = std::max(v1, p.v[i]);
    if (u1 >= u0) {
      const int a = std::max(0, int(std::floor(u0)) - 6), b = std::min(W - 1, int(std::ceil(u1)) + 6);
      const int c = std::max(0, int(std::floor(v0)) - 6), d = std::min(H - 1, int(std::ceil(v1)) + 6);
      if (a <= b && c <= d) roi |= cv::Rect(a, c, b - a + 1, d - c + 1);
    }
    shadow.push_back(options_.contact_shadow ? ShadowBounds(cam, s) : cv::Rect());
    roi |= shadow.back();
  }
  roi &= cv::Rect(0, 0, W, H);
  view.true_mask = cv::Mat::zeros(H, W, CV_8UC1);
  cv::Mat accum;
  if (roi.area() > 0) {
    std::vector<float> depth;
    std::vector<int> id;
    const int middle = int(scenes.size()) / 2;
    for (int si = 0; si < int(scenes.size()); ++si) {
      const Scene& s = scenes[si];
      Rasterise(cam, cache.normalized, s.mesh, projected[si], roi, &depth, &id);
      if (si == middle)
        for (int v = 0; v < roi.height; ++v) {
          std::uint8_t* m = view.true_mask.ptr<std::uint8_t>(v + roi.y) + roi.x;
          const int* row = &id[std::size_t(v) * roi.width];
          for (int u = 0; u < roi.width; ++u) m[u] = row[u] >= 0 ? 255 : 0;
        }
      cv::Mat work;
      cache.background(roi).convertTo(work, CV_32FC3, 1.0 / kBackgroundScale);
      if (options_.contact_shadow) ApplyShadow(cam, cache.normalized, s, studio, roi, shadow[si], &work);
      Shade(cam, cache.normalized, s, projected[si], id, roi, options_.blue_spill, cache.background, &work);
      if (si == 0) {
        accum = work;
      } else {
        accum += work;
      }
    }
    if (scenes.size() > 1) accum *= 1.0 / double(scenes.size());
    if (options_.lens_blur_sigma > 0) {
      // Lens blur inside the region; the background outside it is smooth, so no seam appears.
      const int k = 2 * int(std::ceil(3 * options_.lens_blur_sigma)) + 1;
      cv::GaussianBlur(accum, accum, cv::Size(k, k), options_.lens_blur_sigma, options_.lens_blur_sigma,
                       cv::BORDER_REPLICATE);
    }
  }
  Quantise(cache.background, accum, roi, options_.noise_sigma, HashCombine(noise_seed, std::uint64_t(camera)),
           &view.image);
  return view;
}

RenderedView StudioRenderer::Render(int camera, const Performer& performer, const SimPose& pose,
                                    std::uint64_t noise_seed) const {
  return RenderShutter(camera, performer, {pose}, noise_seed);
}

RenderedView StudioRenderer::RenderShutter(int camera, const Performer& performer, const std::vector<SimPose>& poses,
                                           std::uint64_t noise_seed) const {
  if (camera < 0 || camera >= rig_.CameraCount())
    throw InputError("studio renderer: camera index " + std::to_string(camera) + " is not in the rig");
  if (poses.empty()) throw InputError("studio renderer: no pose to render");
  std::vector<Scene> scenes;
  for (const SimPose& p : poses) scenes.push_back(MakeScene(performer, p, options_));
  return RenderScenes(camera, scenes, noise_seed);
}

std::vector<RenderedView> StudioRenderer::RenderFrameset(const Performer& performer, const SimPose& pose,
                                                         std::uint64_t noise_seed) const {
  return RenderFramesetShutter(performer, {pose}, noise_seed);
}

std::vector<RenderedView> StudioRenderer::RenderFramesetShutter(const Performer& performer,
                                                                const std::vector<SimPose>& poses,
                                                                std::uint64_t noise_seed) const {
  if (poses.empty()) throw InputError("studio renderer: no pose to render");
  std::vector<Scene> scenes(poses.size());
  tbb::parallel_for(0, int(poses.size()),
                    [&](int i) { scenes[i] = MakeScene(performer, poses[i], options_); });
  std::vector<RenderedView> views(rig_.cameras.size());
  tbb::parallel_for(0, rig_.CameraCount(), [&](int c) { views[c] = RenderScenes(c, scenes, noise_seed); });
  return views;
}

cv::Mat StudioRenderer::RenderCleanPlate(int camera, std::uint64_t noise_seed) const {
  if (camera < 0 || camera >= rig_.CameraCount())
    throw InputError("studio renderer: camera index " + std::to_string(camera) + " is not in the rig");
  const CameraCache& cache = Cache(camera);
  cv::Mat out;
  Quantise(cache.background, cv::Mat(), cv::Rect(), options_.noise_sigma, HashCombine(noise_seed, std::uint64_t(camera)),
           &out);
  return out;
}

}  // namespace hullcap::sim
