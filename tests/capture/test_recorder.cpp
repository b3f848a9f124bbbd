// A small recorder for the kill test: records the simulated studio (synthetic frames) with the
// product's Record() until it is killed.
//   capture_test_recorder <out_dir> <cameras> <width> <height> <seconds>
#include "capture/recorder.h"

#include "synthetic_frames.h"
#include "test_rig.h"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  using namespace hullcap::capture;
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s out_dir cameras width height seconds\n", argv[0]);
    return 2;
  }
  const int cameras = std::atoi(argv[2]), width = std::atoi(argv[3]), height = std::atoi(argv[4]);
  const hullcap::Rig rig = testing::SmallRig(cameras, width, height);
  RecordOptions o;
  o.out_dir = argv[1];
  o.rig = rig;
  o.profile.pixel_format = PixelFormat::kBayerRG8;
  o.simulated = true;
  o.simulation.prepared_frames = 30;
  o.simulation.provider = [rig](int camera, std::uint64_t seq, cv::Mat& out) {
    out = testing::SyntheticFrame(camera, seq, rig.cameras[std::size_t(camera)].width,
                                  rig.cameras[std::size_t(camera)].height);
  };
  o.seconds = std::atof(argv[5]);
  o.writer.fsync = FsyncPolicy::kNone;  // a killed process keeps what reached the page cache
  const RecordResult r = Record(o);
  std::printf("%s\n", r.Summary().c_str());
  return r.ok() ? 0 : 1;
}
