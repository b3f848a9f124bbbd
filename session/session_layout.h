// The one place that names a session's folders and files (docs/formats.md, "Session layout"). Every
// stage asks it for the paths it reads and writes, so a folder or a file name is spelled once:
//
//   session.json, rig.json                       the session (session.h)
//   frames/<camera>/<frame>.<png|jpg>            the cameras' images
//   clean_plate/<camera>/<k>.<png|jpg>           the empty studio, per camera
//   silhouettes/<camera>/<frame>.png             keying: 255 = foreground
//   silhouettes/preview/<camera>/<frame>.jpg     keying: overlays of a few frames
//   silhouettes/keying.json, key_options.json    keying: per-frame flags, the options of the run
//   hulls/<frame>.occ, <frame>_surface.ply,      carving (HullFiles: any hull folder)
//     <frame>.ply, <frame>.obj, carve.json, carve_options.json
//   template/template.json                       the body template of a scan
//   tracking/<frame>.json, tracking.json, ...    tracking (TrackingFiles: any tracking folder)
//   export/, report/, review/                    exports, the report, review videos
//   ground_truth/truth.json, joints.csv, segments.csv, silhouettes/<camera>/<frame>.png,
//     occupancy/<frame>.occ                      the simulator's truth
//   <stage folder>/frame_records/<frame>.json    per-frame completion records (resume)
//
// Frames (and clean-plate images) are named by FrameName: six digits, zero-padded.
#pragma once

#include <string>

namespace hullcap {

// "000042": the name of frame 42's files in every per-frame folder.
std::string FrameName(int frame);

// The files of a folder of hulls (<session>/hulls, or another folder given to the carver).
class HullFiles {
 public:
  explicit HullFiles(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  std::string Occupancy(int frame) const;  // <frame>.occ
  std::string Surface(int frame) const;    // <frame>_surface.ply (points with normals)
  std::string Mesh(int frame, const std::string& extension = "ply") const;  // <frame>.ply / .obj
  std::string Index() const;               // carve.json
  std::string Options() const;             // carve_options.json

 private:
  std::string dir_;
};

// The files of a tracking folder (<session>/tracking, or another folder given to the tracker).
class TrackingFiles {
 public:
  explicit TrackingFiles(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  std::string Frame(int frame) const;  // <frame>.json
  std::string Summary() const;         // tracking.json
  std::string Options() const;         // track_options.json
  std::string AnglesCsv() const;       // angles.csv
  std::string JointsCsv() const;       // joints.csv

 private:
  std::string dir_;
};

// A stage's per-frame completion records: <stage folder>/frame_records/<frame>.json.
std::string FrameRecordsDir(const std::string& stage_dir);
std::string FrameRecordPath(const std::string& records_dir, int frame);

class SessionLayout {
 public:
  explicit SessionLayout(std::string session_dir) : dir_(std::move(session_dir)) {}
  const std::string& dir() const { return dir_; }
  std::string In(const std::string& relative) const;  // <session>/<relative>

  std::string SessionFile() const;  // session.json
  std::string FramesDir(const std::string& camera) const;
  std::string FramePath(const std::string& camera, int frame, const std::string& extension) const;
  std::string CleanPlateDir(const std::string& camera) const;
  std::string CleanPlatePath(const std::string& camera, int k, const std::string& extension) const;

  std::string SilhouettesDir() const;
  std::string SilhouetteDir(const std::string& camera) const;
  std::string SilhouettePath(const std::string& camera, int frame) const;
  std::string PreviewDir(const std::string& camera) const;
  std::string PreviewPath(const std::string& camera, int frame) const;
  std::string KeyingReport() const;  // silhouettes/keying.json
  std::string KeyOptions() const;    // silhouettes/key_options.json

  std::string HullsDir() const;
  HullFiles Hulls() const { return HullFiles(HullsDir()); }
  std::string TemplateDir() const;
  std::string TemplatePath() const;  // template/template.json
  std::string TrackingDir() const;
  TrackingFiles Tracking() const { return TrackingFiles(TrackingDir()); }
  std::string ExportDir() const;
  std::string ReportDir() const;
  std::string ReviewDir() const;

  std::string TruthDir() const;  // ground_truth
  std::string TruthFile() const;  // ground_truth/truth.json
  std::string TruthJoints() const;  // ground_truth/joints.csv
  std::string TruthSegments() const;  // ground_truth/segments.csv
  std::string TruthRig() const;  // ground_truth/rig.json (calibration sessions)
  std::string TruthSilhouettesDir() const;
  std::string TruthSilhouettePath(const std::string& camera, int frame) const;
  std::string TruthOccupancyDir() const;
  std::string TruthOccupancyPath(int frame) const;

 private:
  std::string dir_;
};

}  // namespace hullcap
