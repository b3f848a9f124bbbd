// The video module (capture/video_file.h) is loaded at the first video file: found in this build
// tree, and, when it cannot be loaded, a sentence naming the path tried, the loader's reason and
// what to do, not a crash.
#include "capture/video_file.h"
#include "capture/video_import.h"

#include "common/input_error.h"
#include "rigs/ring_rig.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace hullcap {
namespace {

namespace fs = std::filesystem;

// Sets HULLCAP_VIDEO_MODULE for one scope.
class ModuleOverride {
 public:
  explicit ModuleOverride(const std::string& path) { ::setenv("HULLCAP_VIDEO_MODULE", path.c_str(), 1); }
  ~ModuleOverride() { ::unsetenv("HULLCAP_VIDEO_MODULE"); }
};

std::string ErrorOf(void (*f)()) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(VideoModule, TheBuildTreesModuleLoads) {
  ::unsetenv("HULLCAP_VIDEO_MODULE");
  std::unique_ptr<VideoFileReader> reader = NewVideoFileReader();
  ASSERT_NE(reader, nullptr);
  std::string why;
  EXPECT_FALSE(reader->Open("/nonexistent/hullcap-video-module-test.mp4", &why));
  EXPECT_NE(NewVideoFileWriter(), nullptr);
}

TEST(VideoModule, AMissingModuleIsASentenceNamingThePathAndWhatToDo) {
  const std::string missing = "/nonexistent/hullcap_video_io.so";
  ModuleOverride o(missing);
  const std::string e = ErrorOf([] { NewVideoFileReader(); });
  EXPECT_NE(e.find(missing), std::string::npos) << e;
  EXPECT_NE(e.find("not there"), std::string::npos) << e;
  EXPECT_NE(e.find("HULLCAP_VIDEO_MODULE"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([] { NewVideoFileWriter(); }).find(missing), std::string::npos);
}

TEST(VideoModule, AFileThatIsNoModuleGivesTheLoadersReason) {
  const fs::path bad = fs::temp_directory_path() / ("hullcap_video_module_test_" + std::to_string(::getpid()) + ".so");
  {
    std::ofstream out(bad);
    for (int i = 0; i < 100; ++i) out << "not a shared library\n";  // long enough to be read as a header
  }
  ModuleOverride o(bad.string());
  const std::string e = ErrorOf([] { NewVideoFileReader(); });
  fs::remove(bad);
  EXPECT_NE(e.find(bad.string()), std::string::npos) << e;
  EXPECT_NE(e.find("invalid ELF header"), std::string::npos) << e;  // dlerror()'s words
}

TEST(VideoModule, ImportVideoWithoutTheModuleFailsWithTheSentence) {
  const fs::path dir = fs::temp_directory_path() / ("hullcap_video_module_import_" + std::to_string(::getpid()));
  fs::create_directories(dir / "videos");
  RingRigOptions ro;
  ro.ring_heights = {1.5};
  ro.cameras_per_ring = 2;
  ro.width = 32;
  ro.height = 24;
  const Rig rig = MakeRingRig(ro);
  for (const Camera& c : rig.cameras) std::ofstream(dir / "videos" / (c.name + ".mp4")) << "x";
  capture::VideoImportOptions vo;
  vo.out_dir = (dir / "session").string();
  vo.videos_dir = (dir / "videos").string();
  ModuleOverride o("/nonexistent/hullcap_video_io.so");
  std::string e;
  try {
    capture::ImportVideos(rig, vo);
  } catch (const InputError& ex) {
    e = ex.what();
  }
  fs::remove_all(dir);
  EXPECT_NE(e.find("video module"), std::string::npos) << e;
  EXPECT_NE(e.find("/nonexistent/hullcap_video_io.so"), std::string::npos) << e;
}

}  // namespace
}  // namespace hullcap
