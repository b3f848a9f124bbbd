// The session interchange format "hullcap-session/1" (docs/formats.md): session.json, rig.json,
// frames/<camera>/<index>.png, clean_plate/<camera>/<k>.png. Every stage reads and writes it.
//
// In memory, images are cv::Mat CV_8UC3 in OpenCV's BGR channel order; on disk they are 8-bit RGB
// PNG (or JPEG). common/image_codec.h converts at the boundary.
#pragma once

#include "rigs/rig.h"

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace hullcap {

enum class SessionKind { kScan, kPerformance, kCleanPlate, kCalibration };
std::string ToString(SessionKind kind);
// Throws InputError for an unknown kind; `source` names where it came from.
SessionKind ParseSessionKind(const std::string& text, const std::string& source);

struct SessionInfo {
  SessionKind kind = SessionKind::kPerformance;
  std::string rig_file = "rig.json";  // relative to the session folder
  double fps = 30.0;
  int frame_count = 0;
  int first_frame = 0;
  std::string image_format = "png";  // "png" or "jpg"
  // Further optional top-level fields of session.json, preserved verbatim (a JSON object's text).
  std::string extra_json = "{}";
};

// A problem with one frame of one camera: a flagged gap, never a crash.
struct FrameIssue {
  std::string camera;
  int index = 0;             // frame index (or clean-plate index)
  bool clean_plate = false;  // true for clean_plate/ files
  std::string problem;       // "missing", "unreadable: ...", "wrong size ..."
  std::string Describe() const;
};

struct SessionCheckOptions {
  bool decode_images = false;  // also decode every image (slow) to find truncated or wrong-size files
};

struct SessionCheck {
  int frames_expected = 0;  // cameras x frame_count
  int frames_present = 0;
  std::vector<int> clean_plate_counts;  // per camera, in rig order
  std::vector<FrameIssue> issues;
  std::vector<std::string> warnings;  // e.g. a frames/ folder of a camera the rig does not have
  bool ok() const { return issues.empty(); }
  std::string Summary() const;
};

class Session {
 public:
  // Reads and validates session.json and the rig. Throws InputError naming the file and field.
  // A frame count that the frames on disk cannot meet (session.json claiming more frames than the
  // last frame file of any camera) is cut to the frames there are and said in notes(), so no stage
  // sizes its work or memory by a claimed count. A session with no frame files at all (only its
  // hulls or tracking kept) is read as it claims.
  static Session Open(const std::string& dir);
  // Sentences about what Open corrected (e.g. the frame count), for the operator.
  const std::vector<std::string>& notes() const { return notes_; }

  const std::string& dir() const { return dir_; }
  const SessionInfo& info() const { return info_; }
  const Rig& rig() const { return rig_; }
  int first_frame() const { return info_.first_frame; }
  int end_frame() const { return info_.first_frame + info_.frame_count; }  // one past the last

  std::string FramePath(int camera, int frame) const;
  // Clean plate k of a camera: clean_plate/<camera>/; a clean-plate session without that folder
  // has its frames as its plates (plate k = frame first_frame + k).
  std::string CleanPlatePath(int camera, int k) const;
  int CleanPlateCount(int camera) const;  // consecutive files from k = 0

  SessionCheck Check(const SessionCheckOptions& options = {}) const;

  // Reads a frame as BGR. On failure returns an empty Mat and, if `error` is given, a sentence
  // naming the camera and frame (missing, unreadable or truncated, wrong size for the rig).
  cv::Mat ReadFrame(int camera, int frame, std::string* error = nullptr) const;
  cv::Mat ReadCleanPlate(int camera, int k, std::string* error = nullptr) const;

 private:
  cv::Mat ReadImage(const std::string& path, int camera, const std::string& what, std::string* error) const;
  std::string dir_;
  SessionInfo info_;
  Rig rig_;
  std::vector<std::string> notes_;
};

struct SessionWriterOptions {
  int png_compression = 1;  // 0..9; 1 favours speed, the files stay lossless
  int jpeg_quality = 95;
  bool fsync = false;       // fsync every file (recording uses its own raw path instead)
};

// Creates a session folder and writes frames into it. session.json is written at creation with the
// given info and rewritten by Finish(); every file is written atomically.
class SessionWriter {
 public:
  SessionWriter(const std::string& dir, const SessionInfo& info, const Rig& rig,
                const SessionWriterOptions& options = {});
  void WriteFrame(int camera, int frame, const cv::Mat& bgr);
  void WriteCleanPlate(int camera, int k, const cv::Mat& bgr);
  // Writes any extra file relative to the session folder (creating folders), atomically.
  void WriteExtraFile(const std::string& relative_path, const std::string& contents);
  void SetFrameCount(int frame_count) { info_.frame_count = frame_count; }
  void SetExtraJson(const std::string& json_object_text) { info_.extra_json = json_object_text; }
  void Finish();
  const std::string& dir() const { return dir_; }
  const SessionInfo& info() const { return info_; }

 private:
  void WriteImage(const std::string& path, const cv::Mat& bgr);
  std::string dir_;
  SessionInfo info_;
  Rig rig_;
  SessionWriterOptions options_;
};

// session.json text for an info (keys in the documented order).
std::string SessionInfoToJson(const SessionInfo& info);
SessionInfo ParseSessionInfo(const std::string& json_text, const std::string& source);

}  // namespace hullcap
