// The immutable per-camera keying model: the clean-plate statistics turned into per-pixel integer
// thresholds, plus the screen-colour table. Built once per camera (from clean plates and
// KeyerOptions), then shared read-only by every thread that keys that camera's frames; copying a
// KeyerModel is cheap (shared data).
#pragma once

#include "capture/keying/chroma_key.h"
#include "capture/keying/clean_plate_stats.h"
#include "capture/keying/keyer_options.h"
#include "rigs/camera.h"
#include "rigs/rig.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hullcap::keying {

enum class KeyerMode {
  kCombined,    // clean-plate statistics + shadow model + chroma
  kChromaOnly,  // no clean plate: the screen-colour test alone
};
const char* ToString(KeyerMode mode);

class KeyerModel {
 public:
  KeyerModel() = default;  // an empty model (valid() false)
  // Throws InputError when the options are invalid (naming the field) or the size is not positive.
  // An empty `stats` (no clean plate) gives a chroma-only model with a warning saying so; stats of
  // another size are ignored the same way. `hard_shadow_region` (CV_8UC1 of the camera's size,
  // from HardShadowRegion) says where hard shadows may lie; empty = anywhere, another size is
  // ignored with a warning.
  static KeyerModel Build(const std::string& camera, int width, int height, const CleanPlateStats& stats,
                          const KeyerOptions& options, const cv::Mat& hard_shadow_region = cv::Mat());

  bool valid() const { return bool(d_); }
  const std::string& camera() const { return d_->camera; }
  int width() const { return d_->width; }
  int height() const { return d_->height; }
  KeyerMode mode() const { return d_->mode; }
  const KeyerOptions& options() const { return d_->options; }
  int clean_plate_frames() const { return d_->clean_plate_frames; }
  // Model warnings: no clean plate (chroma-only fallback), too few plates, skipped plates.
  const std::vector<std::string>& warnings() const { return d_->warnings; }
  // Mean of (B + G + R) / 3 over the clean plate (0 in chroma-only mode), 8-bit levels.
  double plate_brightness() const { return d_->plate_brightness; }

  // Kernel data, row-major, 8 bytes per pixel in three planes laid out like the image so the box
  // test vectorises (all empty in chroma-only mode). Rule (a) is |I_c - mean_c| <= tol_c for all c.
  const std::uint8_t* mean_bgr() const { return d_->mean_bgr.data(); }  // 3 per pixel: rounded mean
  const std::uint8_t* tol_bgr() const { return d_->tol_bgr.data(); }    // 3 per pixel: round(threshold * sigma), >= 1
  const std::uint16_t* inv_sum() const { return d_->inv_sum.data(); }   // 2^20 / (sum of the means), for rule (b)
  const ChromaTable& chroma() const { return *d_->chroma; }
  // Fixed-point shadow constants (see key_frame.cpp).
  int alpha_min_q() const { return d_->alpha_min_q; }           // outside the hard-shadow region
  int hard_alpha_min_q() const { return d_->hard_alpha_min_q; }  // inside it, or everywhere without one
  int alpha_max_q() const { return d_->alpha_max_q; }
  int chroma_scale_q() const { return d_->chroma_scale_q; }
  int chroma_fraction_q() const { return d_->chroma_fraction_q; }
  int near_scale_q() const { return d_->near_scale_q; }
  int edge_drop_q() const { return d_->edge_drop_q; }  // Q8; < 0 when the edge rule is off
  // Per pixel (row-major) nonzero where the camera sees floor that a shadow can reach; null when
  // the model has no region (hard shadows anywhere).
  const std::uint8_t* hard_shadow_region() const {
    return d_->hard_shadow_region.empty() ? nullptr : d_->hard_shadow_region.data();
  }

 private:
  struct Data {
    std::string camera;
    int width = 0, height = 0;
    KeyerMode mode = KeyerMode::kChromaOnly;
    KeyerOptions options;
    int clean_plate_frames = 0;
    std::vector<std::string> warnings;
    double plate_brightness = 0;
    std::vector<std::uint8_t> mean_bgr, tol_bgr;
    std::vector<std::uint16_t> inv_sum;
    std::vector<std::uint8_t> hard_shadow_region;
    std::shared_ptr<const ChromaTable> chroma;
    int alpha_min_q = 0, hard_alpha_min_q = 0, alpha_max_q = 0, chroma_scale_q = 0, chroma_fraction_q = 0, near_scale_q = 0, edge_drop_q = -1;
  };
  explicit KeyerModel(std::shared_ptr<const Data> d) : d_(std::move(d)) {}
  std::shared_ptr<const Data> d_;
};

// Where the performer's shadows can lie in this camera's view, from the calibration: 255 where the
// pixel's viewing ray meets the floor (z = 0) within `reach` metres of the capture volume's
// footprint, else 0. Rays are cast through every 4th pixel of each axis (the region's edge is
// coarse by design: `reach` is a bound, not a measurement). Empty when reach <= 0.
cv::Mat HardShadowRegion(const Camera& camera, const CaptureVolume& volume, double reach);

}  // namespace hullcap::keying
