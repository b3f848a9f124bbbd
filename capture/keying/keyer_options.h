// Settings of the blue-screen keyer (docs/keying.md). Every field has a default that works on the
// studio's blue screen; AutoTune() refines the thresholds per camera from its clean plate.
//
// A pixel is background when ANY of these holds, else foreground:
//   (a) it matches the per-pixel clean-plate model: max over B, G, R of |I - mean| / sigma <= threshold
//       (the statistical background model of Park & Aggarwal's view-and-model-based tracker);
//   (b) it is a shadow or highlight of the clean plate: I ~ alpha * mean with alpha in
//       [alpha_min, alpha_max] (down to hard_alpha_min where the calibration says a hard shadow
//       can lie) and the chromaticity residual within the tolerance; a deep shadow right next to
//       unchanged background is rejected when blue spill over a nearby garment colour explains it
//       better than a shadow (spill at an outline mimics a shadow; a hard shadow's edge does not);
//   (c) it has the screen's colour (hue window, saturation and value thresholds) and is still
//       near the clean plate (max normalised distance <= near_threshold): slow lighting drift.
// Without a clean plate only (c)'s colour test is left (pure chroma keying).
#pragma once

#include <string>

namespace hullcap::keying {

// The screen's colour in HSV (hue in degrees 0..360, saturation and value 0..1).
struct ChromaKeyOptions {
  double hue_centre_deg = 225.0;     // studio blue; OpenCV's pure blue is 240
  double hue_half_width_deg = 30.0;  // pixels within centre +- half width have the screen's hue
  double saturation_min = 0.45;      // 0..1; below: too grey to be the screen
  double value_min = 0.12;           // 0..1 of full scale; below: too dark to tell (chroma-only mode)
  std::string Check() const;
};

// The per-pixel clean-plate model: mean and standard deviation of each channel.
struct StatisticalOptions {
  int min_clean_plates = 20;     // fewer plates still work but are reported (noisy sigma)
  double threshold = 5.5;        // normalised distance (sigmas) above which a pixel has changed
  double sigma_floor = 1.2;      // 8-bit levels; sigma is never below this (quantisation, few plates)
  double near_threshold = 12.0;  // sigmas; rule (c) applies up to this distance
  // Sigma of a pixel: half its own variance, half the mean variance of its (2r+1)^2 neighbourhood;
  // 20 plates estimate one pixel's sigma only to about +-16%, neighbours share the sensor's noise.
  int sigma_pool_radius = 3;     // pixels; 0 = each pixel's own sigma
  double noise_gain = 1.0;       // sigma multiplier: frames noisier than the clean plate (auto-tuned)
  std::string Check() const;
};

// Shadows on the floor and highlights: the clean plate scaled by alpha, chromaticity kept.
struct ShadowOptions {
  bool enabled = true;
  double alpha_min = 0.30;         // darkest shadow as a fraction of the clean plate's brightness
  // ... where a hard shadow can lie (the hard-shadow region; everywhere when the model has none):
  // a hard key light's shadow can take 75 % of the floor's light.
  double hard_alpha_min = 0.20;
  double alpha_max = 1.25;         // brightest highlight
  double chroma_threshold = 3.5;   // chromaticity residual allowed, in sigmas of each channel
  double chroma_fraction = 0.03;   // plus this fraction of the predicted level (coloured shadow light)
  // Real shadows are soft: next to unchanged background they are barely darker than rule (a)
  // allows. A "shadow" more than edge_alpha_drop darker than that limit within edge_radius pixels
  // of an unchanged pixel is not one; it is a dark body pixel whose blue spill mimics a shadow
  // (dark navy at the outline), so it stays foreground.
  int edge_radius = 2;             // pixels; 0 = off
  double edge_alpha_drop = 0.2;    // brightness ratio; the steepest soft shadow falls ~0.08 per pixel
  // Hard shadows (a key light's sharp edge) are that dark right next to unchanged floor too. Where
  // the camera sees floor a shadow can reach (KeyerModel's hard-shadow region; everywhere when the
  // model has none), such a pixel stays foreground only when it is better explained as blue spill
  // over a garment colour F (an interior foreground pixel within spill_radius, the one that fits
  // best) mixed with the screen, I = S + m (F - S), 0 <= m <= 1, S the plate, than as a shadow,
  // I = alpha S: by the residuals' lengths, one sigma of noise in the spill's favour. With no
  // interior foreground near it, it is a shadow's edge. 0 = always foreground (soft shadows only).
  int spill_radius = 3;            // pixels
  // The hard-shadow region (HardShadowRegion): pixels whose ray meets the floor within this many
  // metres of the capture volume's footprint, where the performer's shadows can fall (a 2 m body
  // under key lights 40 degrees above the floor casts 2.4 m). 0 = no region: everywhere.
  double floor_reach = 2.5;        // metres
  std::string Check() const;
};

// Clean-up of the raw per-pixel decision.
struct CleanupOptions {
  // Outline pixels are mixtures of body and screen (lens blur, spill). One whose colour lies less
  // than this fraction of the way from the clean plate to the nearest interior body colour is
  // mostly screen and is dropped (combined mode; 0 = off). The true mask counts pixel centres.
  double outline_min_mix = 0.25;
  int open_radius = 0;                   // pixels; morphological opening (0 = off)
  int close_radius = 0;                  // pixels; morphological closing (0 = off)
  double min_component_fraction = 2e-4;  // drop foreground components smaller than this share of the image
  double min_component_of_largest = 0.01;  // ... or smaller than this share of the largest component
  double max_hole_fraction = 3e-5;       // fill enclosed background holes up to this share of the image (true
                                         // gaps, between the legs say, can be a few hundred pixels)
  int trimap_radius = 0;                 // pixels; > 0 also makes a trimap (unknown band around the outline)
  std::string Check() const;
};

// Whole-frame sanity checks; a frame that fails is flagged, never dropped silently.
struct FrameCheckOptions {
  double max_foreground_fraction = 0.6;    // more: lens cap, lights off, someone in front of the lens
  double min_foreground_fraction = 2e-4;   // less: nobody in view (empty silhouette)
  double min_brightness_ratio = 0.25;      // frame brightness / clean-plate brightness below: dark frame
  std::string Check() const;
};

struct KeyerOptions {
  ChromaKeyOptions chroma;
  StatisticalOptions stat;
  ShadowOptions shadow;
  CleanupOptions cleanup;
  FrameCheckOptions checks;
  // Empty when valid; otherwise a sentence naming the wrong field.
  std::string Check() const;
  // JSON object text (keys as the field names above, nested by group) and back. FromJson reads a
  // partial object over the defaults; throws InputError naming `source` and the field.
  std::string ToJson() const;
  static KeyerOptions FromJson(const std::string& json_text, const std::string& source);
};

}  // namespace hullcap::keying
