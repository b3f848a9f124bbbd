// The capture profile: how every camera of the studio is configured through GenICam SFNC features,
// how frames are grouped into framesets, and how the stream is tuned. A JSON file
// ("hullcap-capture-profile/1", docs/formats.md) saved with every recording.
#pragma once

#include "capture/pixel_format.h"

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hullcap {
struct Rig;
}

namespace hullcap::capture {

enum class TriggerMode {
  kFreeRun,   // the cameras run at AcquisitionFrameRate (TriggerMode Off)
  kSoftware,  // the host fires TriggerSoftware on every camera, `frame_rate` times a second
  kLine,      // a hardware trigger line (TriggerSource Line0.., the studio's sync generator)
};
const char* TriggerModeName(TriggerMode m);  // "free_run", "software", "line"

// How frames of one instant are recognised across cameras (never by frame id: ids differ between
// cameras and wrap at 16 bits).
enum class Grouping {
  kAuto,       // by trigger for software triggering and the simulated studio, else by timestamp
  kTimestamp,  // by timestamp, on a grid of 1 / frame_rate
  kTrigger,    // by the trigger each frame answers (host trigger times, or a known trigger grid)
};
const char* GroupingName(Grouping g);  // "auto", "timestamp", "trigger"

enum class TimestampClock {
  kCamera,  // the camera's timestamp (synchronised clocks: PTP, or the in-process simulated studio)
  kHost,    // the host's time of arrival (cameras without a common clock)
};
const char* TimestampClockName(TimestampClock c);  // "camera", "host"

// Settings one camera may override (e.g. a darker corner of the studio).
struct CameraOverride {
  std::optional<double> exposure_us;
  std::optional<double> gain;
  std::vector<std::pair<std::string, std::string>> features;  // extra features, in order
};

struct CaptureProfile {
  std::string name = "default";
  // Image format control.
  PixelFormat pixel_format = PixelFormat::kBayerRG8;
  int width = 0;   // pixels; 0 = the rig camera's width (the image must have the rig's size)
  int height = 0;  // pixels; 0 = the rig camera's height
  int offset_x = 0;  // region of interest on the sensor, pixels
  int offset_y = 0;
  // Acquisition control.
  std::optional<double> exposure_us;  // ExposureTime (fallback ExposureTimeAbs); unset = leave as is
  std::optional<double> gain;         // Gain in dB (fallback GainRaw); unset = leave as is
  double frame_rate = 30.0;           // Hz: AcquisitionFrameRate, or the software trigger rate
  TriggerMode trigger = TriggerMode::kFreeRun;
  std::string trigger_source = "Line0";         // for kLine
  std::string trigger_activation = "RisingEdge";  // for kLine; "" = leave as is
  // Features set after the above, in order, as "name": "value" (value converted to the feature's type).
  std::vector<std::pair<std::string, std::string>> features;
  std::map<std::string, CameraOverride> cameras;  // by rig camera name
  // GigE Vision transport.
  int packet_size = 0;           // bytes (GevSCPSPacketSize); 0 = leave the camera's, -1 = negotiate
  int packet_delay_ns = -1;      // inter-packet delay; -1 = leave as is
  int socket_buffer_bytes = 4 << 20;  // fixed receive buffer per stream; 0 = Aravis's automatic size
  bool packet_resend = true;     // ask cameras to resend lost packets
  bool packet_socket = true;     // use the faster packet socket when permitted
  double frame_retention_ms = 0;  // how long an incomplete frame is waited for; 0 = Aravis default
  // Buffers and framesets.
  int buffers_per_camera = 32;  // preallocated stream buffers per camera (about 1 s at 30 fps of slack)
  Grouping grouping = Grouping::kAuto;
  TimestampClock clock = TimestampClock::kCamera;
  double group_window = 0.5;    // fraction of the frame period a frame may lie off its frameset's time
  double frameset_timeout_ms = 250;  // an incomplete frameset is closed this long after it opened
  bool keep_incomplete = true;  // keep framesets with missing cameras (flagged) or drop them
  bool lock_step = true;        // software trigger: wait for every camera's frame before the next trigger

  std::string Check() const;  // empty when valid, else a sentence naming the field
  // Checks the image size against the rig (frames must be exactly the rig camera's size).
  std::string CheckAgainstRig(const Rig& rig) const;
  double FramePeriodNs() const { return 1e9 / frame_rate; }
  // Effective grouping for a source (`simulated`: the in-process simulated studio).
  Grouping EffectiveGrouping(bool simulated) const;
};

// Reads a profile; throws InputError naming the file and field. Fields that are absent keep their
// defaults (an empty object is the default profile).
CaptureProfile LoadCaptureProfile(const std::string& path);
CaptureProfile ParseCaptureProfile(const std::string& json_text, const std::string& source);
std::string CaptureProfileToJson(const CaptureProfile& profile);
void SaveCaptureProfile(const CaptureProfile& profile, const std::string& path);

}  // namespace hullcap::capture
