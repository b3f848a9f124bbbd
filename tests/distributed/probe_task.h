// A synthetic stage for testing and benchmarking the frame runner: a small session written with
// SessionWriter, and a deterministic, CPU-bound per-frame computation that reads the frame's images
// from the session and writes a result file and a record, like a real stage does.
#pragma once

#include "session/session.h"
#include "studio_app/distributed/frame_task.h"

#include <memory>
#include <set>
#include <string>

namespace hullcap::distributed::testing {

struct ProbeSessionOptions {
  int frames = 24;
  int cameras = 3;
  int width = 64, height = 48;  // pixels
  int first_frame = 0;
};
// Writes a session whose frames differ from each other (a moving pattern per camera).
void WriteProbeSession(const std::string& dir, const ProbeSessionOptions& options);

struct ProbeOptions {
  int work_rounds = 4;        // smoothing passes per image: the CPU cost of a frame
  int sleep_ms = 0;           // extra wall time per frame (for tests that stop a run midway)
  std::set<int> flag_frames;  // frames reported as flagged (an expected bad outcome)
  std::set<int> fail_frames;  // frames whose run() throws (an error such as a full disk)
  std::string out_subdir = "probe";  // outputs in <session>/<out_subdir>/
};

// Per frame <session>/<out_subdir>/<frame>.bin (the smoothed images) and the frame record; finish()
// writes <out_subdir>/probe.json with every record in frame order.
FrameTask MakeProbeTask(std::shared_ptr<const Session> session, const ProbeOptions& options);

// The per-frame computation alone: an order-dependent checksum of `rounds` integer smoothing passes
// over every camera image of the frame (single-threaded).
std::uint64_t ProbeChecksum(const Session& session, int frame, int rounds, std::string* result_bytes);

}  // namespace hullcap::distributed::testing
