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
  kRangeOfMotion,    // a range-of-motion trial: arm circles and elbow bends, then each leg swung and bent
};
const char* MotionName(Motion m);                                     // "scan", "walk_in_place", ...
Motion ParseMotion(const std::string& name);                           // throws InputError
std::vector<Motion> AllPerformanceMotions();  // the six performances (not scan, not range_of_motion)
int DefaultFrameCount(Motion m);                                       // >= 100 for performances

// How a performer holds the scan pose. People do not stand in the ideal A-pose: their elbows are
// bent, often forward, knees slightly bent, arms at different angles, feet at different widths,
// the body a little leant or turned. The defaults are the ideal pose of Motion::kScanPose.
struct ScanPoseOptions {
  double arm_abduction_deg = 40;  // upper arms from the torso (sideways)
  double arm_flexion_deg = 0;     // upper arms forward
  double arm_rotation_deg = 0;    // external rotation of the upper arms: the elbow's bend turns from
                                  // forward (0) towards outward (+) or inward (-)
  double elbow_flexion_deg = 4;
  double hip_abduction_deg = 7;   // each leg out from the vertical: the feet's width apart
  double knee_flexion_deg = 0;    // the hips flex by half of it, so the trunk stays over the feet
  double lean_deg = 0;            // the whole body forward (+) or back about the feet
  double side_lean_deg = 0;       // the whole body towards the performer's left (+)
  double turn_deg = 0;            // heading away from the scan direction, towards the left (+)
  double asymmetry = 0;           // left arm and leg angles x (1 + a), right x (1 - a); |a| <= 0.3
  std::string Check() const;      // empty when valid, else a sentence naming the field
};

// The scan pose held as `options` says, feet flat on the floor, centred on the world origin.
SimPose ScanPoseWith(const Performer& performer, const ScanPoseOptions& options);

// The pose at a frame (30 fps unless given); deterministic, smooth in time.
SimPose MotionPose(Motion m, const Performer& performer, int frame, double fps = 30.0);
// The same at any time (seconds), e.g. sub-frame samples for motion blur. Motions are centred on
// the world origin (x, y); the soles' lowest point is on the floor.
SimPose MotionPoseAt(Motion m, const Performer& performer, double seconds);

}  // namespace hullcap::sim
