// Imports one video file per camera (what FreeMoCap, Pose2Sim, EasyMocap and Theia3D start from) into
// a session "hullcap-session/1" (docs/formats.md), through OpenCV's FFmpeg backend. The frames, the
// clean plate and session.json are written by the session writer (session/session.h) exactly as
// `hullcap record to-session` writes them; what the videos lacked is listed in session.json ("video")
// and the absent frame files are the flagged gaps every stage already handles.
//
// Synchronisation is by frame index: session frame f of camera c is frame f + offset[c] of its video
// (negative offsets allowed: the camera started late). A flash (one frame where every camera's mean
// brightness jumps) can find the offsets instead.
#pragma once

#include "session/session.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace hullcap::capture {

// Video frames of every camera's video: `first` .. `first + count - 1` (count -1: to the end).
struct VideoFrameRange {
  int first = 0;
  int count = -1;
  bool given = false;  // false: derived (all frames outside the clean-plate range)
};

// Parses "A:B" (video frames A .. B-1, as a Python slice), "A:" (A to the end) or "A" (that one frame).
// Throws InputError naming `what`.
VideoFrameRange ParseVideoFrameRange(const std::string& text, const std::string& what);
// Parses "cam03=2" (frames; negative allowed) into `offsets`. Throws InputError naming `what`.
void ParseVideoOffset(const std::string& text, std::map<std::string, int>* offsets, const std::string& what);

enum class VideoSync { kFrameIndex, kFlash };

struct FlashSyncOptions {
  double search_seconds = 10.0;  // the flash is looked for in the first this-many seconds of each video
  double min_jump = 20.0;        // 8-bit levels: the rise of the mean brightness from one frame to the next
  double min_contrast = 5.0;     // the rise must be this many times the video's median frame-to-frame change
};

struct VideoImportOptions {
  std::string out_dir;                    // session folder to create
  std::vector<std::string> videos;        // one per rig camera: in rig order, or each named after its camera
  std::string videos_dir;                 // or: a folder with one video per camera, "<camera name>.<ext>"
  std::string kind = "performance";       // session kind: performance, scan, clean_plate
  VideoFrameRange frames;                 // the take (video frames, before offsets)
  int number_from = -1;                   // session index of the take's first frame; -1 = its video frame number
  std::map<std::string, int> offsets;     // camera name -> frames its video is ahead (explicit wins over flash)
  VideoSync sync = VideoSync::kFrameIndex;
  FlashSyncOptions flash;
  double fps = 0;                         // session frame rate; 0 = the first video's
  // Clean plate: a time range of the same videos (seconds, [from, to), not part of the take), or
  // separate videos (a folder, one per camera, matched by name). At most max_plate_frames are taken,
  // spread over the range. The keyer wants at least min_plate_frames (its statistical model).
  double plate_from_s = -1, plate_to_s = -1;
  std::string plate_videos_dir;
  int max_plate_frames = 60;
  int min_plate_frames = 0;               // 0 = the keyer's own minimum (KeyerOptions::stat.min_clean_plates)
  SessionWriterOptions writer;
  bool overwrite = false;                 // replace an existing session folder (one with session.json)
  std::function<void(int done, int total)> progress;  // per session frame; total may grow (unknown length)
  std::string Check() const;              // empty, or a sentence naming the field
};

struct VideoCameraImport {
  std::string camera;
  std::string file;
  std::string codec;            // FourCC the container states ("" when unknown)
  double fps = 0;               // the video's
  int declared_frames = 0;      // the container's frame count (0 = unknown)
  int offset = 0;               // frames, as used
  int flash_frame = -1;         // video frame of the flash (flash sync)
  int frames_written = 0;
  int frames_flagged = 0;       // session frames of this camera without an image
  int plate_frames = 0;         // clean-plate frames written
  std::vector<std::string> problems;  // sentences naming the file (short, damaged, undecodable frames)
};

struct VideoImportResult {
  std::string session_dir;
  int first_frame = 0;          // session index of the first frame
  int frame_count = 0;
  int first_video_frame = 0;    // video frame (before offsets) of session frame first_frame
  double fps = 0;
  int frames_written = 0;       // camera images
  int frames_flagged = 0;       // camera images missing
  std::vector<VideoCameraImport> cameras;  // rig order
  std::vector<std::string> warnings;
  double seconds = 0;
  std::string Summary() const;
};

// Throws InputError for bad options, a camera without a video (or a file that does not exist), a video
// of another size than its rig camera (before any frame is decoded), a clean plate of fewer frames than
// the keyer needs or a clean-plate video that cannot be opened, a take overlapping the clean-plate
// range, no video that can be opened, or too little free disk. A short, damaged or unopenable video
// of the take is not an error: it is named and its missing frames are flagged (for an unopenable
// one, all of them: that camera is unknown to every later stage, like a camera that failed).
VideoImportResult ImportVideos(const Rig& rig, const VideoImportOptions& options);

// The video of each rig camera (rig order): `videos` matched by name when every file is named after a
// camera, else in rig order; or the files of `dir` named after the cameras. Throws InputError.
std::vector<std::string> MatchVideosToCameras(const Rig& rig, const std::vector<std::string>& videos,
                                              const std::string& dir, const std::string& what);

// Video files OpenCV's FFmpeg backend reads are recognised by these extensions (lower case).
bool IsVideoFileName(const std::string& path);

}  // namespace hullcap::capture
