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
#include "rigs/voxel_grid.h"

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

// The whole session in this process (the carve stage, carve_stage.h, frame after frame, carve.json
// rewritten every 10 frames so that a crash keeps what was done). Throws InputError for an
// unreadable session or bad options; per-frame problems are flagged. progress(done, total) after
// each frame. The records keep every figure (the hulls themselves are released).
SessionCarveResult CarveSession(const std::string& session_dir, const SessionCarveOptions& options,
                                const std::function<void(int, int)>& progress = nullptr);

// The options as JSON text (written as carve_options.json).
std::string CarveOptionsToJson(const SessionCarveOptions& options);

// A frame's entry of carve.json (its record for the frame runner: deterministic apart from the
// carve_ms/surface_ms/mesh_ms timings), and the figures read back from one (the hull itself is not in
// it). FromJson throws InputError naming `source`.
std::string FrameCarveRecordJson(const FrameCarveRecord& record);
FrameCarveRecord FrameCarveRecordFromJson(const std::string& json_text, const std::string& source);

// Writes carve.json ("hullcap-hulls/1") at `path` from the frames' entries in frame order.
void WriteCarveIndexFile(const std::string& path, const std::string& session_dir, const SessionCarveOptions& options,
                         const VoxelGrid& grid, const std::vector<std::string>& entries, int frames_carved,
                         int frames_flagged, bool complete);

}  // namespace hullcap
