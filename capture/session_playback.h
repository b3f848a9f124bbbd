// Plays a session's frames through the simulated studio's cameras: frame seq k of the recording
// shows session frame first_frame + k, so a simulated performance (sim/, written by `hullcap
// simulate`) is filmed by the real acquisition code and keeps the frame indices of its ground truth.
#pragma once

#include "capture/frame_source.h"
#include "session/session.h"

#include <memory>
#include <string>

namespace hullcap::capture {

struct SessionPlayback {
  SimulatedStudioOptions studio;  // provider + prepared_frames = the session's frame count
  int first_frame = 0;            // record with RecordOptions::frame_offset = first_frame
  int frame_count = 0;            // and last_seq = frame_count - 1 to play it once
  std::shared_ptr<const Session> session;
};

// A frame the session lacks shows black on that camera (and says so through `warning`, once).
SessionPlayback PlaySession(const std::string& session_dir);

}  // namespace hullcap::capture
