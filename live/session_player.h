// A recorded or simulated session played as if live: its framesets decoded into memory before the
// clock starts (PNG decoding is no part of what a live camera delivers), then handed to the live
// pipeline in a loop on the wall clock's frame grid. `hullcap live --play` and the end of
// `hullcap demo` run it.
#pragma once

#include "live/live_pipeline.h"
#include "session/frameset.h"

#include <atomic>
#include <functional>
#include <vector>

namespace hullcap {
class Session;
}

namespace hullcap::live {

// The session's first `count` framesets (fewer when it has fewer), every camera decoded (cameras
// and frames in parallel); a missing or unreadable image is an empty one with its problem, as the
// keyer's file source gives it. Throws InputError for a session without frames or count < 1.
std::vector<Frameset> PreloadFramesets(const Session& session, int count);

// Hands the framesets in a loop at `fps` for `duration` seconds, each at its due time on the grid
// (captured = the moment it is handed in); tick() after every hand-in (progress lines). Setting
// `*stop` (a closed window) ends the playback early, at the next frame due.
void PlayFramesets(const std::vector<Frameset>& frames, double fps, double duration, LivePipeline& pipeline,
                   const std::function<void()>& tick = nullptr, const std::atomic<bool>* stop = nullptr);

}  // namespace hullcap::live
