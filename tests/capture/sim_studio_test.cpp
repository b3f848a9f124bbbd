// The simulated performer through the real acquisition code: a session written by the simulator
// is played through sixteen in-process Aravis fake cameras, recorded and converted back; the
// recorded session equals the simulated one and keeps its frame indices (and so its ground truth).
#include "capture/recorder.h"
#include "capture/recording_convert.h"
#include "capture/recording_reader.h"
#include "capture/session_playback.h"

#include "rigs/rig_io.h"
#include "session/session.h"
#include "sim/simulate.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <unistd.h>

#include <filesystem>

namespace hullcap::capture {
namespace {
namespace fs = std::filesystem;

TEST(SimulatedPerformer, RecordedSessionEqualsTheSimulatedOne) {
  const fs::path base = fs::temp_directory_path() / ("hullcap_simrec_" + std::to_string(::getpid()));
  fs::remove_all(base);
  sim::SimulateOptions so;
  so.out_dir = (base / "sim").string();
  so.rig = LoadRig(std::string(HULLCAP_SOURCE_DIR) + "/rigs/studio16_640x480.json");
  so.motion = sim::Motion::kGestures;
  so.frame_count = 6;
  so.first_frame = 30;
  so.clean_plate_frames = 0;
  so.truth_voxel_size = 0;
  so.write_true_silhouettes = false;
  sim::Simulate(so);

  const SessionPlayback play = PlaySession(so.out_dir);
  RecordOptions o;
  o.out_dir = (base / "rec").string();
  o.rig = play.session->rig();
  o.profile.pixel_format = PixelFormat::kRGB8;
  o.profile.frame_rate = 10;  // pixels, not rate, are compared: leave the fake cameras headroom
  o.simulated = true;
  o.simulation = play.studio;
  o.frame_offset = play.first_frame;
  o.last_seq = play.frame_count - 1;
  o.seconds = 10;
  const RecordResult r = Record(o);
  std::printf("%s\n", r.Summary().c_str());
  ASSERT_TRUE(r.ok()) << r.message;

  SessionExportOptions eo;
  eo.session_dir = (base / "captured").string();
  const SessionExportResult ex = ExportSession(Recording::Open(o.out_dir), eo);
  std::printf("%s\n", ex.Summary().c_str());
  const Session simulated = Session::Open(so.out_dir);
  const Session captured = Session::Open(eo.session_dir);
  // The same frame indices as the simulation (and so as its ground truth) ...
  EXPECT_GE(captured.first_frame(), simulated.first_frame());
  EXPECT_EQ(captured.end_frame(), simulated.end_frame());
  EXPECT_LE(captured.first_frame(), simulated.first_frame() + 1);  // the first may be cut by start-up
  // ... and the same pixels, for every camera and frame recorded.
  int compared = 0;
  for (int f = captured.first_frame(); f < captured.end_frame(); ++f)
    for (int c = 0; c < captured.rig().CameraCount(); ++c) {
      const cv::Mat a = captured.ReadFrame(c, f), b = simulated.ReadFrame(c, f);
      ASSERT_FALSE(a.empty()) << "camera " << c << " frame " << f;
      ASSERT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "camera " << c << " frame " << f;
      ++compared;
    }
  EXPECT_GE(compared, 16 * 5);
  fs::remove_all(base);
}

}  // namespace
}  // namespace hullcap::capture
