#include "capture/recording_format.h"

#include <algorithm>

namespace hullcap::capture {

std::size_t RecordingCamera::PayloadBytes() const { return FrameBytes(width, height, format); }

bool RecordingFrameset::Complete() const {
  return std::all_of(state.begin(), state.end(), [](SlotState s) { return s == SlotState::kFilled; });
}

std::vector<int> RecordingFrameset::MissingCameras() const {
  std::vector<int> out;
  for (int c = 0; c < int(state.size()); ++c)
    if (state[c] != SlotState::kFilled) out.push_back(c);
  return out;
}

}  // namespace hullcap::capture
