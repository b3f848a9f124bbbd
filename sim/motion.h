// Motions of the simulated performer at a given frame rate, joint angles within human limits.
#pragma once

#include "sim/performer.h"

#include <string>
#include <vector>

namespace hullcap::sim {

enum class Motion {
  kScanPose,         // A-pose: arms 30-45 degrees from the torso, legs apart, facing the known direction
  kWalkInPlace,
  kWalkPath,         // walking along a path inside the capture volume
  kGestures,         // wave, reach, point, raise both hands
  kSquatLift,
  kTurn,             // turning on the spot
  kArmAgainstTorso,  // an arm pressed against the torso (the hard case)
};
const char* MotionName(Motion m);                                     // "scan", "walk_in_place", ...
Motion ParseMotion(const std::string& name);                           // throws InputError
std::vector<Motion> AllPerformanceMotions();
int DefaultFrameCount(Motion m);                                       // >= 100 for performances

// The pose at a frame (30 fps unless given); deterministic, smooth in time.
SimPose MotionPose(Motion m, const Performer& performer, int frame, double fps = 30.0);

}  // namespace hullcap::sim
