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
// The same at any time (seconds), e.g. sub-frame samples for motion blur. Motions are centred on
// the world origin (x, y); the soles' lowest point is on the floor.
SimPose MotionPoseAt(Motion m, const Performer& performer, double seconds);

}  // namespace hullcap::sim
