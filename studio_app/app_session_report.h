// The session report (`hullcap report`, and the last stage of `hullcap demo`): rendered offscreen
// with VTK, the hull with the fitted skeleton for chosen frames from several viewpoints and the camera
// rig; joint angles and the fit over time as PNG plots; one HTML page linking them with the session's
// statistics — capture (dropped and incomplete framesets), keying, carving, tracking — and, for a
// simulated session, the accuracy against its ground truth.
#pragma once

#include <string>
#include <vector>

namespace hullcap::app {

struct SessionReportOptions {
  std::string tracking_dir;    // "" = <session>/tracking
  std::string template_path;   // "" = the template named in <tracking dir>/tracking.json
  std::string out_dir;         // "" = <session>/report
  std::vector<int> frames;     // frames to render; empty = first, middle, last and the worst fit
  std::vector<std::string> plot_joints = {"LeftArm", "RightArm", "LeftForeArm", "RightForeArm",
                                          "LeftUpLeg", "RightUpLeg", "LeftLeg", "RightLeg"};
  int image_size = 480;        // pixels, square views; 64..4096
  std::string Check() const;   // empty when valid, else a sentence naming the field
};

struct SessionReportResult {
  std::string index_html;      // absolute path of the page
  int images = 0;              // PNG files written
  int frames_tracked = 0, frames_ok = 0, frames_flagged = 0;
  double mean_joint_error_cm = -1;                 // against ground truth, when the session has it
  std::vector<std::string> accuracy_lines;         // the accuracy table, when measured
  double seconds = 0;
  std::string Summary() const;
};

// Throws InputError for bad options or a session that was never tracked; a missing hull mesh or
// statistics file leaves its part of the page out and says so on the page.
SessionReportResult WriteSessionReport(const std::string& session_dir, const SessionReportOptions& options);

}  // namespace hullcap::app
