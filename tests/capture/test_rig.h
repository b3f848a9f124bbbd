// Small rigs for capture tests (ring rigs: valid cameras that see the capture volume).
#pragma once

#include "rigs/ring_rig.h"

namespace hullcap::capture::testing {

inline Rig SmallRig(int cameras, int width, int height) {
  RingRigOptions o;
  o.name = "test" + std::to_string(cameras);
  o.width = width;
  o.height = height;
  o.cameras_per_ring = cameras % 2 == 0 && cameras >= 2 ? cameras / 2 : cameras;
  o.ring_heights = cameras % 2 == 0 && cameras >= 2 ? std::vector<double>{0.8, 2.2} : std::vector<double>{1.2};
  return MakeRingRig(o);
}

}  // namespace hullcap::capture::testing
