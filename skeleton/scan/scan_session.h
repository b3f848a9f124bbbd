// The personal template of a scan session (`hullcap scan`): picks the scan frame, reads its hull as
// `hullcap carve` wrote it (<session>/hulls/<frame>.occ, <frame>_surface.ply, optionally the mesh
// <frame>.ply), builds the template (template_builder.h) and writes, next to the template file:
//   template.json        the body template ("hullcap-template/1", skeleton/template_io.h)
//   scan.png             the frontal silhouette with its features, joints and segments
//   scan_features.json   the silhouette features and joint centres found ("hullcap-scan-features/1")
//   scan_options.json    the options of the run
// docs/formats.md ("Scan outputs") documents the two JSON files.
#pragma once

#include "skeleton/scan/template_builder.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap {

struct ScanSessionOptions {
  int frame = -1;             // -1 = choose: the usable hull nearest the session's middle frame
  std::string out;            // template file; empty = <session>/template/template.json
  bool with_mesh = true;      // store the hull's mesh <frame>.ply in the template when it exists
  int picture_scale = 2;      // screen pixels per silhouette pixel of scan.png (1..8)
  std::string performer;      // free text stored in the template's provenance
  TemplateBuilderOptions builder;
  std::string Check() const;  // empty when valid, else a sentence naming the field
  std::string ToJson() const; // the options as run (scan_options.json)
};

struct ScanSessionResult {
  std::string session_dir;
  std::string hull_dir;                 // <session>/hulls
  std::string template_path;            // written only when the build is ok
  std::string out_dir;                  // folder of the template and the other outputs
  int frame = -1;
  std::string frame_choice;             // "requested", "middle frame", "nearest usable hull to the middle"
  TemplateBuildResult build;
  std::vector<std::string> written;     // files written, in order
  double seconds = 0;

  bool ok() const { return build.ok(); }
  // Frame, height, bone lengths (cm), warnings; or the reason the scan cannot be used.
  std::string Summary() const;
};

// Stages reported to progress(done, total): choose frame, read hull, build, write.
// Throws InputError naming the file when the session, its hulls or an output cannot be read or
// written; a hull that is missing gets a sentence telling the operator to key and carve first.
// A scan that cannot be used is not an exception: result.build.status and reason say why; the
// picture, features and options are still written (no template).
ScanSessionResult BuildSessionTemplate(const std::string& session_dir, const ScanSessionOptions& options = {},
                                       const std::function<void(int, int)>& progress = nullptr);

// The features and joints of a build as JSON text (scan_features.json).
std::string ScanFeaturesToJson(const TemplateBuildResult& build, int frame);

}  // namespace hullcap
