// Keying one camera image: the per-frame entry point, callable from any thread (live capture hook,
// per-frame distributed processing, the session driver). KeyFrame(model, image) never throws for a
// bad frame: a wrong size, a missing image, a black or fully covered view, or an empty silhouette is
// a flag in the result with a sentence naming the camera and frame.
#pragma once

#include "capture/keying/keyer_model.h"
#include "capture/keying/mask_cleanup.h"
#include "session/silhouette_flags.h"

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::keying {

// The silhouette flags (kFlagMissing, ..., kUnusableFlags, FlagNames) are the session format's
// (session/silhouette_flags.h): the keyer writes them, the carver respects them.
using hullcap::FlagNames;
using hullcap::kUnusableFlags;
using hullcap::ParseFlagName;
using KeyFlag = hullcap::SilhouetteFlag;
using hullcap::kFlagAllForeground;
using hullcap::kFlagChromaOnly;
using hullcap::kFlagDark;
using hullcap::kFlagEmpty;
using hullcap::kFlagMissing;
using hullcap::kFlagTouchesBorder;
using hullcap::kFlagWrongSize;

struct KeyResult {
  cv::Mat mask;                     // CV_8UC1, 255 = foreground; empty for missing / wrong-size frames
  cv::Mat trimap;                   // CV_8UC1 0/128/255 when cleanup.trimap_radius > 0
  std::uint32_t flags = 0;
  double foreground_fraction = 0;   // after the clean-up
  double raw_foreground_fraction = 0;  // before the clean-up
  double brightness_ratio = 0;      // frame brightness / clean-plate brightness (0 in chroma-only mode)
  int outline_dropped = 0;          // outline pixels dropped as mostly screen
  CleanupStats cleanup;
  std::vector<std::string> warnings;  // one sentence per problem, naming camera and frame
  bool usable() const { return (flags & kUnusableFlags) == 0; }
};

// Per-thread buffers for KeyFrame; optional (a thread-local one is used when null).
struct KeyScratch {
  cv::Mat raw;
  CleanupScratch cleanup;
};

// The kernel, in three steps (KeyRaw runs them all):
//  1. KeyRows: rules (a) to (c) per pixel for rows [y0, y1) into `raw` (CV_8UC1 of the model's size,
//     allocated by the caller), as RawClass codes; `image` must be CV_8UC3 of the model's size.
//     Returns the sum of B + G + R over those rows (for the brightness check). In chroma-only mode
//     it writes the final 0 / 255 directly.
//  2. ResolveShadowEdges: deep-shadow pixels near unchanged background become foreground when
//     blue spill over a foreground colour within shadow.spill_radius explains them better than a
//     shadow does (always, with spill_radius 0); the others are a hard shadow's edge (background).
//     Needs the rows within max(edge_radius, spill_radius) of [y0, y1) done by step 1.
//  3. FinishRaw: codes to 0 / 255.
//  4. RefineOutline (combined mode, cleanup.outline_min_mix > 0): outline pixels that are mostly
//     screen by their mixing ratio are dropped. Returns how many.
enum RawClass : std::uint8_t {
  kRawUnchanged = 0,    // rule (a): matches the clean plate
  kRawChanged = 1,      // (between the passes of step 1 only)
  kRawDeepShadow = 2,   // rule (b), far darker than rule (a)'s limit: step 2 decides
  kRawKeyed = 4,        // changed, but background by rule (b) or (c)
  kRawEdgeForeground = 8,  // a deep shadow that step 2 decided is foreground (spill at an outline)
  kRawForeground = 255,
};
std::uint64_t KeyRows(const KeyerModel& model, const cv::Mat& image, int y0, int y1, cv::Mat* raw);
void ResolveShadowEdges(const KeyerModel& model, const cv::Mat& image, cv::Mat* raw, int y0, int y1);
void FinishRaw(cv::Mat* raw, int y0, int y1);
int RefineOutline(const KeyerModel& model, const cv::Mat& image, cv::Mat* raw);
// All three steps over the whole image, optionally row-parallel; `raw` is (re)allocated. Returns
// the channel sum as KeyRows does.
std::uint64_t KeyRaw(const KeyerModel& model, const cv::Mat& image, cv::Mat* raw, bool parallel);

struct KeyFrameOptions {
  int frame = -1;           // frame index, for messages only (-1: not named)
  bool parallel_rows = true;  // split the kernel over rows with TBB (turn off when the caller is parallel)
};

KeyResult KeyFrame(const KeyerModel& model, const cv::Mat& image, const KeyFrameOptions& options = {},
                   KeyScratch* scratch = nullptr);

// A whole frameset: images[i] is keyed with models[i], cameras in parallel.
std::vector<KeyResult> KeyFrameset(const std::vector<KeyerModel>& models, const std::vector<cv::Mat>& images,
                                   int frame = -1);

// Float reference of the per-pixel rules (a) to (c) (docs/keying.md) straight from the clean-plate
// mean, the effective sigma (EffectiveSigma) and exact HSV, as for a model without a hard-shadow
// region (shadows down to shadow.hard_alpha_min); slow. For tests of the integer kernel.
bool ReferenceIsForeground(const cv::Vec3b& bgr, const cv::Vec3f& mean, const cv::Vec3f& sigma, bool have_plate,
                           const KeyerOptions& options);

}  // namespace hullcap::keying
