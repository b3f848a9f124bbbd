// The carve stage (session/frame_stage.h): per frame the visual hull of the session's silhouettes,
// written to <session>/hulls (docs/formats.md, "Hulls"), and at the end carve.json and
// carve_options.json merged from the frames' records in frame order. `hullcap carve`, `hullcap batch
// --stages carve` and CarveSession run it; the live studio calls Carve() on silhouettes in memory.
//
// A camera whose silhouette is missing, unreadable, the wrong size or flagged by the keyer is
// unknown for that frame (it carves nothing) and the frame is flagged; the session continues. When
// the session has ground truth (ground_truth/occupancy/), each hull is compared with it.
#pragma once

#include "carve/session_carver.h"
#include "session/frame_stage.h"
#include "session/occupancy_io.h"
#include "session/silhouette_set.h"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hullcap {

class Session;

class CarveStage final : public FrameStage {
 public:
  // Reads the rig and silhouettes/keying.json, checks the options and the frame range, checks the free
  // space and creates the output folder (writes no file). Throws InputError for bad options, a
  // session without silhouettes/, an unreadable keying.json or a first frame outside the session.
  // With StageIo::kMemory it only reads the rig (no silhouettes/, no keying.json, no folder).
  CarveStage(std::shared_ptr<const Session> session, const SessionCarveOptions& options, StageIo io = StageIo::kFiles);

  // In memory: the hull of one frame's silhouettes (one per rig camera), compared with `truth` when
  // given and on the same grid. The record keeps the hull itself (occupancy, surface, mesh).
  FrameCarveRecord Carve(const SilhouetteSet& silhouettes, const OccupancyGrid* truth = nullptr) const;

  // The file source: a frame's silhouettes as silhouettes/ holds them, with the keyer's flags.
  SilhouetteSet ReadSilhouettes(int frame) const;
  // The file sink: writes the frame's hull files (atomically), returns their paths, and releases the
  // bulk of the record (occupancy, surface, mesh), keeping its figures.
  std::vector<std::string> WriteHull(FrameCarveRecord* record) const;

  // Chained after the key stage in one run (hullcap batch), before the keyer has written keying.json:
  // one camera's keying of a frame, as keying.json will hold it, stands in for the file's.
  struct KeyerVerdict {
    std::string camera;
    std::uint32_t flags = 0;  // SilhouetteFlag bits
    std::string warning;
  };
  // Inputs(frame) and ReadSilhouettes(frame) with the frame's keying given (every keyed camera, in
  // keying.json's order) instead of keying.json's as read when the stage was built.
  FrameInputs Inputs(int frame, const std::vector<KeyerVerdict>& keying) const;
  SilhouetteSet ReadSilhouettes(int frame, const std::vector<KeyerVerdict>& keying) const;
  // Run(frame) on silhouettes already in memory: the hull carved, its files written and the outcome,
  // the record (hull released) in *kept and, when given, the surface moved into *surface.
  FrameOutcome RunOn(const SilhouetteSet& silhouettes, FrameCarveRecord* kept, SurfaceCloud* surface = nullptr) const;

  // FrameStage
  std::string name() const override { return "carve"; }
  const std::vector<int>& frames() const override { return frames_; }
  std::string base_dir() const override;
  std::string records_dir() const override;
  std::vector<std::string> output_dirs() const override { return {out_dir_}; }
  FrameInputs Inputs(int frame) const override;
  FrameOutcome Run(int frame) const override;
  void Finish(const std::vector<FrameRecord>& records) override;

  const std::string& out_dir() const { return out_dir_; }
  const SessionCarveOptions& options() const { return options_; }
  const VoxelGrid& grid() const { return grid_; }
  // After Finish: the figures of every frame with a result (seconds left 0).
  const SessionCarveResult& result() const { return result_; }
  // carve.json from the frames' entries (FrameCarveRecordJson) in frame order; CarveSession also
  // writes it as it goes, so a crash keeps what was done.
  void WriteIndex(const std::vector<std::string>& entries, int frames_carved, int frames_flagged, bool complete) const;
  // Run(frame), keeping the frame's record with every figure in *kept (the hull released).
  FrameOutcome RunFrame(int frame, FrameCarveRecord* kept) const;

 private:
  // The files a frame reads: Inputs() lists them and ReadSilhouettes/Carve read them.
  std::string SilhouettePath(int camera, int frame) const;
  std::string TruthPath(int frame) const;
  // The silhouettes from silhouettes/; reason(camera) is the keyer's verdict ("" = usable).
  SilhouetteSet ReadSilhouettesFlagged(int frame, const std::function<std::string(const std::string&)>& reason) const;

  std::shared_ptr<const Session> session_;
  SessionCarveOptions options_;
  StageIo io_;
  std::string options_json_;
  std::string out_dir_;
  VoxelGrid grid_;
  std::vector<int> frames_;
  std::map<std::pair<std::string, int>, std::string> keyer_flags_;  // (camera, frame) -> why unusable
  std::map<int, std::string> keying_per_frame_;  // what keying.json says of each frame (the fingerprint)
  std::string keying_whole_;                      // keying.json's text when it is not readable per frame
  SessionCarveResult result_;
};

}  // namespace hullcap
