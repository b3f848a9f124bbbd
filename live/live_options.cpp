#include "live/live_options.h"

namespace hullcap::live {

const char* ToString(WhenFull when_full) { return when_full == WhenFull::kDrop ? "drop" : "wait"; }

std::string LiveOptions::Check() const {
  if (input_capacity < 1 || input_capacity > 64)
    return "input_capacity must be between 1 and 64 framesets (got " + std::to_string(input_capacity) + ").";
  if (max_in_flight < 1 || max_in_flight > 256)
    return "max_in_flight must be between 1 and 256 frames (got " + std::to_string(max_in_flight) + ").";
  if (handoff_capacity < 1 || handoff_capacity > 64)
    return "handoff_capacity must be between 1 and 64 frames (got " + std::to_string(handoff_capacity) + ").";
  if (when_full != WhenFull::kDrop && when_full != WhenFull::kWait) return "when_full must be drop or wait.";
  return "";
}

}  // namespace hullcap::live
