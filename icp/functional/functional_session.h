// The functional refinement of a scan's template from a recorded range-of-motion session (keyed and
// carved like any performance): `hullcap scan <scan> --rom <trial>`. Reads the trial's hull
// surfaces, refines the joint centres (functional_joints.h), writes the refined template over the
// scan's (the seed is kept beside it as template_seed.json) and functional.json, the report.
#pragma once

#include "icp/functional/functional_joints.h"

#include <functional>
#include <string>

namespace hullcap {

struct FunctionalSessionOptions {
  FunctionalJointOptions joints;
  int first_frame = -1;   // -1 = the trial's first frame
  int frame_count = -1;   // -1 = to its end
  int frame_step = 3;     // every n-th frame (neighbouring frames add little), >= 1
  std::string Check() const;
};

struct FunctionalSessionResult {
  FunctionalJointResult refinement;
  std::string template_path, seed_path, report_path;
  std::vector<std::string> skipped;  // frames without a usable hull, each a sentence
};

// template_path: the scan's template (replaced by the refined one); trial_dir: the range-of-motion
// session with hulls/. Throws InputError naming the file or folder when they cannot be read or
// written, or when the trial has no usable hull at all.
FunctionalSessionResult RefineTemplateFromTrial(const std::string& template_path, const std::string& trial_dir,
                                                const FunctionalSessionOptions& options = {},
                                                const std::function<void(int, int)>& progress = nullptr);

// The report as JSON text (functional.json, docs/formats.md "Scan outputs").
std::string FunctionalReportToJson(const FunctionalSessionResult& result, const std::string& trial_dir);

}  // namespace hullcap
