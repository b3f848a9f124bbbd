// Per-camera tuning of the keyer from its clean plate and a few frames:
//  - stat.threshold from the clean plate's own noise: the plates are split in two halves; a model
//    of one half keys the other, and the threshold is the smallest that keeps the false-positive
//    rate on the empty studio under target_false_positive_rate (times a safety margin);
//  - the screen-colour window (hue centre and width, saturation and value minima) from the
//    clean plate's colours;
//  - the sample frames' noise against the plate's (median |z| of the background): sigma is scaled
//    when the frames are noisier (stat.noise_gain);
//  - then the tuned keyer runs on the sample frames: if their background still speckles (noise or
//    flicker the plates did not show), the threshold is raised until it does not.
// Thresholds never leave [min_threshold, max_threshold]; what was done is described in notes.
#pragma once

#include "capture/keying/clean_plate_stats.h"
#include "capture/keying/keyer_options.h"

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

namespace hullcap::keying {

struct AutoTuneOptions {
  double target_false_positive_rate = 2e-6;  // share of empty-studio pixels allowed over the threshold
  double threshold_margin = 1.15;            // safety factor on the measured threshold
  double min_threshold = 4.0;                // sigmas
  double max_threshold = 12.0;               // sigmas
  bool tune_chroma = true;                   // screen-colour window from the clean plate
  double hue_margin_deg = 12.0;              // added to the screen's measured hue spread
  double max_speckle_fraction = 1e-4;        // frames: raw foreground removed as specks, share of the image
  std::string Check() const;
};

struct AutoTuneResult {
  KeyerOptions options;            // the base options with the tuned fields
  bool tuned_threshold = false;
  bool tuned_chroma = false;
  double plate_sigma_median = 0;   // levels, median over pixels of the largest channel sigma
  double measured_threshold = 0;   // sigmas, before margin and clamping
  double plate_false_positive_rate = 0;  // of the tuned threshold on the held-out half
  double frame_speckle_fraction = 0;     // after tuning, mean over the sample frames
  double frame_noise_gain = 0;           // frame noise / clean-plate noise (0: no frames)
  std::vector<std::string> notes;  // one sentence each, naming the camera
  std::string Summary() const;
};

// `plates`: the camera's clean-plate frames (CV_8UC3, the camera's size; others are skipped);
// `frames`: a few performance frames (may be empty). Throws InputError for invalid options.
// plate_stats, when given, is ComputeCleanPlateStats of the same plates (the caller's, so that the
// statistics of all plates are computed once per camera, not once per use).
AutoTuneResult AutoTune(const std::string& camera, int width, int height, const std::vector<cv::Mat>& plates,
                        const std::vector<cv::Mat>& frames, const KeyerOptions& base,
                        const AutoTuneOptions& options = {}, const CleanPlateStats* plate_stats = nullptr);

}  // namespace hullcap::keying
