// Carving a whole session: per frame, the silhouettes written by `hullcap key`
// (<session>/silhouettes/<camera>/<frame>.png) carve a hull written to <session>/hulls/
// (docs/formats.md, "Hulls"). A frame whose silhouette is missing, unreadable, the wrong size or
// flagged by the keyer is carved with that camera unknown, and the frame is flagged; the session
// continues. When the session has ground truth (ground_truth/occupancy/), each hull is compared
// with it voxel for voxel.
#pragma once

#include "carve/carve_options.h"
#include "carve/carve_result.h"
#include "carve/hull_accuracy.h"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hullcap {

struct SessionCarveOptions {
  CarveOptions carve;
  int first_frame = -1;        // -1 = the session's first frame
  int frame_count = -1;        // -1 = to the session's end
  bool write_occupancy = true; // <frame>.occ
  bool write_surface = true;   // <frame>_surface.ply (points with normals)
  bool write_ply = true;       // <frame>.ply mesh
  bool write_obj = false;      // <frame>.obj mesh
  std::string out_dir;         // empty = <session>/hulls
  std::string Check() const;   // empty when valid, else a sentence naming the field
};

struct UnknownCamera {
  std::string camera;
  std::string why;  // "missing", "unreadable", "wrong size 320x240", "flagged by the keyer: ..."
};

struct FrameCarveRecord {
  int frame = 0;
  bool flagged = false;                   // status not ok, or a camera without a usable silhouette
  CarveResult result;                     // occupancy, surface and mesh are released after writing
  std::vector<UnknownCamera> unknown_cameras;
  std::optional<HullAccuracy> truth;      // when the session has ground truth for this frame
};

struct SessionCarveResult {
  std::string out_dir;
  int frames = 0;
  int flagged = 0;
  std::vector<FrameCarveRecord> records;
  double seconds = 0;
  std::string Summary() const;  // a few lines: frames, flagged, volumes, suspects, truth figures
};

// Throws InputError for an unreadable session or bad options; per-frame problems are flagged.
// progress(done, total) after each frame.
SessionCarveResult CarveSession(const std::string& session_dir, const SessionCarveOptions& options,
                                const std::function<void(int, int)>& progress = nullptr);

// The options as JSON text (written as carve_options.json).
std::string CarveOptionsToJson(const SessionCarveOptions& options);

// The same work in parts, for a runner that spreads the frames over processes (docs/distributed.md):
// CarveSession is PlanCarveSession, CarveSessionFrame per frame and WriteCarveIndex.
struct CarveSessionModels;  // the rig, the voxel grid and the keyer's flags (session_carver.cpp)
struct CarveSessionPlan {
  std::string session_dir;     // as given
  std::string out_dir;         // options.out_dir or <session>/hulls
  SessionCarveOptions options;
  int first_frame = 0, end_frame = 0;  // frames [first_frame, end_frame)
  std::shared_ptr<const CarveSessionModels> models;
};
// Reads the session, its rig and silhouettes/keying.json. Throws InputError for an unreadable
// session or keying.json, bad options, no silhouettes/ folder, or a first frame outside the session.
// Creates the output folder (writes no file).
CarveSessionPlan PlanCarveSession(const std::string& session_dir, const SessionCarveOptions& options);

// One frame: reads its silhouettes, carves, writes its hull files (atomically) and lists them in
// *files; compares with the ground truth when present. The record keeps the figures (the occupancy,
// surface and mesh are released); *entry_json (optional) receives the frame's entry of carve.json.
FrameCarveRecord CarveSessionFrame(const CarveSessionPlan& plan, int frame, std::vector<std::string>* files = nullptr,
                                   std::string* entry_json = nullptr);

// <out>/carve.json from the frames' entries (CarveSessionFrame's entry_json) in frame order.
void WriteCarveIndex(const CarveSessionPlan& plan, const std::vector<std::string>& entries, int frames_carved,
                     int frames_flagged, bool complete);

}  // namespace hullcap
