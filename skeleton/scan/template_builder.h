// The automatic personal body template from a scan (hierarchical-ICP paper, section 2.2): from the
// hull of a scan frameset (occupancy at 5 mm and its surface points with normals) to a BodyTemplate
// with the standard 17-joint skeleton (humanoid.h) in the scan pose, bone lengths, default limits
// and the surface segmented into body parts.
//
// Steps: ExtractScanBody (the performer's component, checks, PCA orientation, facing) ->
// ResampleCanonical + RenderFrontal (the virtual frontal camera) -> FindSilhouetteFeatures (head
// top, neck, armpits, shoulders, hands, crotch, feet) -> FindScanJoints (2D features, ratios and
// the body's own depth to 3D joint centres) -> BuildHumanoidModel -> SegmentScanPoints.
// docs/template_builder.md describes each step and its measured accuracy.
#pragma once

#include "session/occupancy_io.h"
#include "skeleton/body_template.h"
#include "skeleton/scan/scan_body.h"
#include "skeleton/scan/scan_joints.h"
#include "skeleton/scan/scan_segmentation.h"
#include "skeleton/scan/scan_status.h"
#include "skeleton/scan/scan_view.h"
#include "skeleton/scan/silhouette_features.h"
#include "skeleton/scan/template_plausibility.h"

#include <string>
#include <vector>

namespace hullcap {

struct TemplateBuilderOptions {
  ScanBodyOptions body;
  SilhouetteFeatureOptions features;  // `pixel` is set from the hull's voxel size
  ScanJointRatios ratios;
  ScanSegmentationOptions segmentation;
  TemplatePlausibilityOptions plausibility;
  double max_voxel_size = 0.02;       // metres: coarser hulls cannot show the features
  std::string Check() const;          // empty when valid, else a sentence naming the field
};

struct TemplateBuildResult {
  ScanStatus status = ScanStatus::kOk;
  std::string reason;                 // a sentence for the operator when status != kOk
  std::vector<std::string> warnings;

  ScanBody body;                      // the performer's component and orientation
  CanonicalVolume volume;             // the body in its canonical frame
  FrontalView view;                   // the virtual frontal camera's picture
  SilhouetteFeatures features;
  ScanJoints joints;
  BodyTemplate body_template;         // valid (Check() empty) when ok()
  TemplatePlausibility plausibility;  // findings; a refused one makes the status kImplausibleTemplate

  double height = 0;                  // standing height, metres
  int surface_points = 0;             // surface points given
  int kept_points = 0;                // of them on the performer's body component
  double ms = 0;                      // wall-clock time of the build, milliseconds

  bool ok() const { return status == ScanStatus::kOk; }
  // Accepted, but with plausibility warnings the operator should look at.
  bool doubtful() const { return ok() && !plausibility.findings.empty(); }
  // A few lines: status or reason, height, facing, joints, bone lengths, points per segment.
  std::string Summary() const;
};

// surface_points, surface_normals: the hull's surface points with outward unit normals, each half a
// voxel out from a surface voxel (the carver's SurfaceCloud: ExtractSurface, or <frame>_surface.ply).
// mesh (optional): the hull's mesh, segmented like the points and stored in the template.
// Throws InputError for bad options, a hull coarser than max_voxel_size, or a surface whose normals
// and points disagree in number; a scan that cannot be used is a status with a reason.
TemplateBuildResult BuildTemplateFromScan(const OccupancyGrid& hull, const std::vector<Eigen::Vector3f>& surface_points,
                                          const std::vector<Eigen::Vector3f>& surface_normals,
                                          const TemplateBuilderOptions& options = {},
                                          const TemplateMesh* mesh = nullptr);

}  // namespace hullcap
