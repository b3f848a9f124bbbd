// A small simulated take for the live tests: 8 cameras 320x240, a few frames of gestures, clean
// plates, and a ground-truth body template (the true skeleton in the scan pose with its hull).
#pragma once

#include "rigs/rig.h"

#include <filesystem>
#include <string>

namespace hullcap::testing {

struct LiveTake {
  std::string session_dir;    // a performance session with frames/ and clean_plate/
  std::string template_path;  // template.json
  int first_frame = 10;
  int frame_count = 3;
};
// The take's rig: 8 cameras 320x240 on two rings.
Rig LiveTakeRig();
LiveTake MakeLiveTake(const std::filesystem::path& dir, int frame_count = 3);
// The template of another body than the take's (taller and heavier), written to `path`: fitted to
// the take it gives flagged frames.
std::string MakeOtherBodyTemplate(const std::filesystem::path& path);

}  // namespace hullcap::testing
