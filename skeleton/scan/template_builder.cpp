#include "skeleton/scan/template_builder.h"

#include "common/input_error.h"
#include "skeleton/humanoid.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

namespace hullcap {

namespace {

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

std::string TemplateBuilderOptions::Check() const {
  if (std::string p = body.Check(); !p.empty()) return "body: " + p;
  SilhouetteFeatureOptions fo = features;
  fo.pixel = 0.005;
  if (std::string p = fo.Check(); !p.empty()) return "features: " + p;
  if (std::string p = ratios.Check(); !p.empty()) return "ratios: " + p;
  if (std::string p = plausibility.Check(); !p.empty()) return p;
  if (!(segmentation.arm_run_margin_px >= 0) || !(segmentation.neck_margin >= 0))
    return "segmentation: margins must not be negative.";
  if (!(max_voxel_size > 0)) return "max_voxel_size must be positive.";
  return "";
}

std::string TemplateBuildResult::Summary() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  if (!ok()) {
    s << "scan " << ToString(status) << ": " << reason;
    return s.str();
  }
  const KinematicModel& m = body_template.model;
  s.precision(3);
  if (doubtful())
    s << "template accepted with " << plausibility.findings.size()
      << " plausibility warning(s): look at the scan picture before tracking with it\n  ";
  s << "template: height " << height << " m, facing (" << body.forward.x() << ", " << body.forward.y() << ", "
    << body.forward.z() << "), " << m.JointCount() << " joints, " << body_template.surface.size() << " surface points";
  s.precision(0);
  s << ", " << ms << " ms\n";
  const std::vector<int> per = body_template.PointsPerSegment();
  s.precision(1);
  for (int i = 0; i < m.JointCount(); ++i)
    s << "  " << m.name(i) << ": bone " << 100.0 * m.bone_length(i) << " cm, " << per[i] << " points\n";
  for (const std::string& w : warnings) s << "  warning: " << w << "\n";
  return s.str();
}

TemplateBuildResult BuildTemplateFromScan(const OccupancyGrid& hull, const std::vector<Eigen::Vector3f>& points,
                                          const std::vector<Eigen::Vector3f>& normals,
                                          const TemplateBuilderOptions& options, const TemplateMesh* mesh) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string p = options.Check(); !p.empty()) throw InputError("template builder options: " + p);
  if (!(hull.grid.voxel_size > 0) || hull.grid.voxel_size > options.max_voxel_size + 1e-12)
    throw InputError("scan hull: voxels of " + std::to_string(hull.grid.voxel_size * 1000.0) +
                     " mm are too coarse for a template (at most " + std::to_string(options.max_voxel_size * 1000.0) +
                     " mm; scans are carved at 5 mm).");
  if (normals.size() != points.size())
    throw InputError("scan surface: " + std::to_string(points.size()) + " points but " +
                     std::to_string(normals.size()) + " normals.");
  TemplateBuildResult res;
  res.surface_points = int(points.size());
  auto finish = [&](ScanStatus status, const std::string& reason) {
    res.status = status;
    res.reason = reason;
    res.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };

  res.body = ExtractScanBody(hull, options.body);
  res.warnings.insert(res.warnings.end(), res.body.warnings.begin(), res.body.warnings.end());
  if (res.body.status != ScanStatus::kOk) return finish(res.body.status, res.body.reason);
  res.height = res.body.height;

  res.volume = ResampleCanonical(res.body.body, res.body);
  res.view = RenderFrontal(res.volume);
  SilhouetteFeatureOptions fo = options.features;
  fo.pixel = hull.grid.voxel_size;
  res.features = FindSilhouetteFeatures(res.view.mask, fo);
  res.warnings.insert(res.warnings.end(), res.features.warnings.begin(), res.features.warnings.end());
  if (!res.features.ok()) return finish(res.features.status, res.features.reason);

  res.joints = FindScanJoints(res.volume, res.view, res.features, options.ratios);
  if (!res.joints.ok) return finish(ScanStatus::kFeatureNotFound, res.joints.reason);

  BodyTemplate& bt = res.body_template;
  try {
    // A bent elbow or knee shows its hinge's axis: across the bend.
    bt.model = HingeAxesAcrossTheBend(BuildHumanoidModel(res.joints.world));
  } catch (const InputError& e) {
    return finish(ScanStatus::kFeatureNotFound, std::string("The skeleton could not be built: ") + e.what());
  }
  bt.forward = res.body.forward;
  bt.up = res.body.up;

  // Surface points of the performer's component only (debris dropped), each to its segment.
  const OccupancyGrid& b = res.body.body;
  const double s = b.grid.voxel_size;
  for (std::size_t n = 0; n < points.size(); ++n) {
    const Eigen::Vector3d inside = points[n].cast<double>() - 0.5 * s * normals[n].cast<double>();
    const Eigen::Vector3d f = (inside - b.grid.origin) / s;
    const int i = int(std::floor(f.x())), j = int(std::floor(f.y())), k = int(std::floor(f.z()));
    if (!b.grid.Contains(i, j, k) || !b.occupied[std::size_t(b.grid.Index(i, j, k))]) continue;
    const float len = normals[n].norm();
    if (!(len > 0.5f)) continue;
    bt.surface.positions.push_back(points[n]);
    bt.surface.normals.push_back(normals[n] / len);
  }
  res.kept_points = bt.surface.size();
  if (res.kept_points == 0)
    return finish(ScanStatus::kEmptyHull, "The scan's surface has no points on the performer's body; carve the "
                                          "frame again with surface output.");
  bt.surface.segment =
      SegmentScanPoints(bt.surface.positions, res.volume, res.view, res.features, res.joints, options.segmentation);
  if (mesh && !mesh->empty()) {
    bt.mesh = *mesh;
    bt.mesh.vertex_segment =
        SegmentScanPoints(bt.mesh.vertices, res.volume, res.view, res.features, res.joints, options.segmentation);
  }
  bt.provenance.voxel_size = s;
  bt.provenance.builder = "hullcap template builder (frontal silhouette features)";
  bt.provenance.created = UtcNow();
  if (const std::string p = bt.Check(); !p.empty())
    return finish(ScanStatus::kFeatureNotFound, "The segmented template is incomplete: " + p);
  res.plausibility = CheckTemplatePlausibility(bt, res.height, res.body.body, options.plausibility);
  if (res.plausibility.refused()) return finish(ScanStatus::kImplausibleTemplate, res.plausibility.RefusalReason());
  for (const PlausibilityFinding& f : res.plausibility.findings)
    res.warnings.push_back("plausibility (" + f.check + "): " + f.message);
  return finish(ScanStatus::kOk, "");
}

}  // namespace hullcap
