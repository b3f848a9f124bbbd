// The keying record of a session, <session>/silhouettes/keying.json ("hullcap-keying/1",
// docs/formats.md "Silhouettes"): per camera the mode and settings used, its warnings, and one
// entry per frame with the flags, so the carver can skip silhouettes that are not usable.
#pragma once

#include "capture/keying/keyer_options.h"
#include "capture/keying/mask_metrics.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::keying {

struct KeyedFrameRecord {
  int frame = 0;
  std::uint32_t flags = 0;          // KeyFlag bits
  double foreground_fraction = 0;
  std::string warning;              // sentences joined by "; " (empty when fine)
  bool usable() const;              // no flag of kUnusableFlags
};

struct CameraEvaluation {            // against the true silhouettes (usable frames only), when available
  MaskComparison total;
  double min_frame_iou = 1.0;
  int min_frame = -1;
  int frames = 0;
};

struct CameraKeyingRecord {
  std::string camera;
  std::string mode;                 // "combined" or "chroma_only"
  int clean_plate_frames = 0;
  KeyerOptions settings;            // as used (after auto-tuning)
  bool auto_tuned = false;
  std::string tuning;               // one-line summary of the tuning
  std::vector<std::string> warnings;
  std::vector<KeyedFrameRecord> frames;
  bool has_evaluation = false;
  CameraEvaluation evaluation;
  int FlaggedFrames() const;
};

struct KeyingReport {
  std::string session;              // session folder as given
  int first_frame = 0;
  int frame_count = 0;
  std::vector<CameraKeyingRecord> cameras;

  const CameraKeyingRecord* Find(const std::string& camera) const;
  // Flags of one silhouette; kFlagMissing when the camera or frame has no record.
  std::uint32_t Flags(const std::string& camera, int frame) const;
  std::string ToJson() const;
  // Throws InputError naming `source` and the field.
  static KeyingReport FromJson(const std::string& json_text, const std::string& source);
};

void SaveKeyingReport(const KeyingReport& report, const std::string& path);  // atomic
KeyingReport LoadKeyingReport(const std::string& path);

}  // namespace hullcap::keying
