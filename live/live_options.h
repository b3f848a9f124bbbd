// How the live pipeline (live_pipeline.h) treats the framesets it is handed.
#pragma once

#include <string>

namespace hullcap::live {

// What happens to a frameset handed in while the entrance queue is full.
enum class WhenFull {
  kDrop,  // it is dropped whole and counted (live cameras: the newest frame cannot wait)
  kWait,  // Push() waits for room (a recorded take where every frame must be processed)
};
const char* ToString(WhenFull when_full);

struct LiveOptions {
  // Framesets waiting at the entrance for the key stage. Small, so that a pipeline that falls behind
  // drops whole framesets early instead of building latency.
  int input_capacity = 2;
  // Frames admitted and not yet out (waiting or in a stage). A frameset arriving when this many are
  // in flight is dropped too: frames queued behind the slowest stage only add latency. With 2, one
  // frame is in the slowest stage (tracking) while the next is keyed and carved for it: on two cores
  // that is as fast as 3 or 4 at half the latency (docs/live.md); more cores may gain from 3.
  int max_in_flight = 2;
  // Frames waiting between two stages (key -> carve, carve -> track). A full hand-off makes the
  // stage before it wait, so frames are dropped only at the entrance, never half-processed.
  int handoff_capacity = 1;
  WhenFull when_full = WhenFull::kDrop;
  // Start each frame's fit from the last frame's pose when that fit was ok; after a frame that was
  // not ok the next starts from the template alone.
  bool from_previous = true;
  // Hand the camera images on to the per-frame callback (LiveFrame::images), for a window that shows
  // them; off, they are released as soon as they are keyed.
  bool keep_images = false;
  std::string Check() const;  // empty when valid, else a sentence naming the field
};

}  // namespace hullcap::live
