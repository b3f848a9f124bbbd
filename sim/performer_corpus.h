// A validation corpus of simulated performers that are not the simulator's mean body: heights,
// segment proportions, breadths, depth, build and clothing drawn from published adult
// anthropometry, each holding the scan pose the way people really do (elbows bent in any
// direction, knees soft, arms at different angles, feet at different widths, a small lean and
// turn). Two disjoint parts: `tune` is for choosing methods and constants; `heldout` (other
// bodies, drawn from another stream) is for reporting. docs/simulator.md, "Validation corpus",
// lists the distributions and their sources.
#pragma once

#include "sim/motion.h"
#include "sim/performer.h"

#include <string>
#include <vector>

namespace hullcap::sim {

enum class CorpusSplit { kTune, kHeldOut };
const char* CorpusSplitName(CorpusSplit s);        // "tune", "heldout"
CorpusSplit ParseCorpusSplit(const std::string&);  // throws InputError

struct CorpusPerformer {
  std::string name;            // "tune-03", "heldout-11": unique across the corpus
  CorpusSplit split = CorpusSplit::kTune;
  bool female = false;         // which of the two survey populations the body was drawn from
  PerformerOptions performer;  // height, build, seed, clothing, proportions
  ScanPoseOptions scan_pose;   // how this performer holds the scan pose
  std::string Describe() const;  // one line: height, build, the notable proportions and pose
};

// The performers of one part, in a fixed order; deterministic (the same on every machine).
std::vector<CorpusPerformer> ValidationCorpus(CorpusSplit split);
// A performer by name from either part; throws InputError naming the known names' pattern.
CorpusPerformer FindCorpusPerformer(const std::string& name);

}  // namespace hullcap::sim
