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
  // in flight is dropped too: frames queued behind the slowest stage only add latency. With 3, one
  // frame can wait between carving and tracking while tracking (the slowest stage) works, so the
  // tracker never waits for the next frame's carve: on an otherwise idle 2-core machine 3 kept up
  // with 30 fps (0.3 % dropped) where 2 dropped 4 % (docs/live.md); on a machine loaded by other
  // work more only add latency.
  int max_in_flight = 3;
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
