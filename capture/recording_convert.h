// Converts a raw recording to the session interchange format (frames/<camera>/<index>.png through
// session/session.h) and a session back to a raw recording.
#pragma once

#include "capture/pixel_format.h"
#include "capture/recording_reader.h"
#include "capture/recording_writer.h"
#include "session/session.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap::capture {

struct SessionExportOptions {
  std::string session_dir;          // the session folder to create
  SessionWriterOptions writer;      // PNG compression etc.
  Demosaic demosaic = Demosaic::kBilinear;
  std::string kind;                 // session kind; "" = the recording's
  int first_frameset = 0;           // export framesets first_frameset .. (index positions)
  int frameset_count = -1;          // how many; -1 = to the end
  std::function<void(int done, int total)> progress;  // per frameset
  std::string Check() const;
};

struct SessionExportResult {
  std::string session_dir;
  int framesets = 0;      // framesets of the recording
  int frame_count = 0;    // session frames (first .. last frameset, gaps included)
  int frames_written = 0;
  int frames_missing = 0;  // camera frames the session lacks (flagged gaps)
  std::int64_t first_seq = 0;  // frameset seq of the first session frame
  int first_frame = 0;         // its session frame index: seq + the recording's frame offset
  std::vector<std::string> flagged;  // one sentence per incomplete or unreadable frameset
  std::string Summary() const;
};

// Session frame index = frameset seq + the recording's frame offset (0 unless it was recorded from
// a played-back session); framesets the recording lacks and cameras a frameset lacks are missing
// frames, listed in session.json ("capture") and flagged by Session::Check.
SessionExportResult ExportSession(const Recording& recording, const SessionExportOptions& options);

struct RecordingImportOptions {
  std::string recording_dir;  // the recording folder to create
  PixelFormat format = PixelFormat::kRGB8;  // RGB8 is lossless for 8-bit sessions
  RecordingWriterOptions writer;
  std::function<void(int done, int total)> progress;
  std::string Check() const;
};

struct RecordingImportResult {
  std::string recording_dir;
  int framesets = 0;
  int frames_written = 0;
  int frames_missing = 0;
  std::string Summary() const;
};

// Frames a session lacks become missing slots of their frameset.
RecordingImportResult ImportSession(const std::string& session_dir, const RecordingImportOptions& options);

}  // namespace hullcap::capture
