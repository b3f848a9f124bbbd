// Internal to hullcap_capture (included only by capture/*.cpp): small helpers around Aravis.
// Not part of the module's interface; the public headers never include Aravis or glib.
#pragma once

#include "capture/camera_array.h"
#include "capture/capture_profile.h"

#include <arv.h>

#include <string>
#include <utility>
#include <vector>

namespace hullcap::capture::aravis {

// The message of a GError (and frees it); "" when there was none.
std::string TakeError(GError** error);

std::string BufferStatusName(ArvBufferStatus status);  // "missing packets", "timeout", ...

bool FeatureAvailable(ArvCamera* camera, const char* feature);
// Current value of any feature as text, or "n/a".
std::string FeatureText(ArvCamera* camera, const char* feature);
// Sets a feature from text whatever its GenICam type; returns "" or the camera's reason.
std::string SetFeatureText(ArvCamera* camera, const std::string& feature, const std::string& value);

std::vector<std::string> AvailablePixelFormats(ArvCamera* camera);
std::vector<std::pair<std::string, std::string>> CurrentSettings(ArvCamera* camera);

// Applies the profile (with the camera's override) to one camera: range checking on, then pixel
// format, region, exposure, gain, frame rate, triggers, extra features, GigE transport. Appends a
// report per setting and a sentence per problem (naming camera and feature).
void ApplyProfile(ArvCamera* camera, const CameraSpec& spec, const CaptureProfile& profile,
                  std::vector<FeatureReport>* reports, std::vector<std::string>* problems);

// Stream options of the profile (socket buffer, packet resend, frame retention) for GigE streams.
void ConfigureGvStream(ArvStream* stream, const CaptureProfile& profile);

}  // namespace hullcap::capture::aravis
