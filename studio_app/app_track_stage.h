// The stages after the template: tracking a performance session's hulls with the hierarchical ICP,
// exporting the motion (BVH, CSV, JSON) and the report, and the accuracy against the simulator's
// ground truth when the session has it. Used by `hullcap demo`.
#pragma once

#include <string>
#include <vector>

namespace hullcap::app {

struct TrackStageResult {
  bool ok = false;
  int frames = 0, frames_ok = 0, frames_flagged = 0;
  double track_seconds = 0, export_seconds = 0, report_seconds = 0;
  double mean_joint_error_cm = -1;          // against ground truth, when present
  std::vector<std::string> summary_lines;   // accuracy table and output paths
};

TrackStageResult RunTrackStages(const std::string& session_dir, const std::string& template_path, bool report,
                                const std::string& stage_label);

}  // namespace hullcap::app
