// Tracking a performance session: per frame, the hull's surface points (written by `hullcap carve`)
// are fitted with the hierarchical ICP against the body template, and the pose is written to
// <session>/tracking/<frame, 6 digits>.json; then the summary (tracking_io.h). Frames are independent
// by default and run in parallel; TrackFrame is the per-frame unit a distributed runner calls.
#pragma once

#include "icp/hierarchical_icp.h"
#include "icp/icp_model.h"
#include "icp/tracking_io.h"

#include <functional>
#include <string>
#include <vector>

namespace hullcap {

struct TrackOptions {
  FrameFitOptions fit;
  IcpModelOptions model;
  // Start each frame from the previous frame's pose (when that frame was ok). Frames then run in
  // order, one at a time, and a frame's result depends on the frames before it; a poor fit still falls
  // back to the template-only search (FrameFitOptions::recover).
  bool from_previous = false;
  int first_frame = -1;      // -1 = the session's first frame
  int frame_count = -1;      // -1 = to the session's end
  std::string hull_dir;      // "" = <session>/hulls
  std::string out_dir;       // "" = <session>/tracking
  std::string Check() const; // empty when valid, else a sentence naming the field
};

// The hull surface of a frame: <hull dir>/<frame>_surface.ply, else the surface extracted from
// <hull dir>/<frame>.occ. Returns false (and a sentence in *why) when neither is usable.
bool LoadHullSurface(const std::string& hull_dir, int frame, std::vector<Eigen::Vector3f>* points,
                     std::vector<Eigen::Vector3f>* normals, std::string* file, std::string* why);

// One frame: read its hull, fit (from `start` if given), write its pose file into out_dir (atomically).
// A missing or unreadable hull is a failed frame with the reason, not an exception. workspace: the
// calling thread's (FitFrame's buffers reused from frame to frame); null = a fresh one.
TrackedFrame TrackFrame(const IcpModel& model, const std::string& session_dir, int frame,
                        const TrackOptions& options, const BodyPose* start = nullptr,
                        FitWorkspace* workspace = nullptr);

struct TrackSessionResult {
  std::string out_dir;
  std::vector<TrackedFrame> frames;  // in frame order
  int ok = 0, poor = 0, failed = 0, missing_hulls = 0;
  double seconds = 0;
  std::string Summary() const;  // a few lines: counts, time per frame, figures, the flagged frames
};

// Tracks the session's frames and writes every pose file, the summary files and track_options.json.
// Throws InputError for an unreadable session or template, or bad options. progress(done, total).
TrackSessionResult TrackSession(const std::string& session_dir, const std::string& template_path,
                                const TrackOptions& options,
                                const std::function<void(int, int)>& progress = nullptr);

// The options as JSON (written as track_options.json).
std::string TrackOptionsToJson(const TrackOptions& options);

// Where a session's hulls are read from and its poses written to (the options' folders or the defaults).
std::string TrackHullDir(const std::string& session_dir, const TrackOptions& options);
std::string TrackOutDir(const std::string& session_dir, const TrackOptions& options);

// The session's summary files as TrackSession writes them, from the frames in frame order:
// tracking.json, joints.csv, angles.csv (tracking_io.h) and track_options.json, in TrackOutDir.
// seconds: the run's wall-clock time. Throws InputError when the folder cannot be written.
void WriteTrackSummary(const KinematicModel& model, const std::vector<TrackedFrame>& frames,
                       const std::string& session_dir, const std::string& template_path,
                       const TemplateProvenance& provenance, double fps, const TrackOptions& options,
                       double seconds);

}  // namespace hullcap
