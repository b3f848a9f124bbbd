// A real SIGKILL of a recorder in the middle of a session leaves a readable recording up to the
// last complete frameset.
#include "capture/recording_convert.h"
#include "capture/recording_format.h"
#include "capture/recording_reader.h"

#include "synthetic_frames.h"
#include "tests/support/time_scale.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace hullcap::capture {
namespace {
namespace fs = std::filesystem;

std::size_t IndexedFramesets(const std::string& dir, int cameras) {
  std::error_code ec;
  const auto size = fs::file_size(fs::path(dir) / "index.bin", ec);
  if (ec || size < kIndexHeaderBytes) return 0;
  return (size - kIndexHeaderBytes) / IndexEntryBytes(cameras);
}

TEST(RecorderKill, SigkillMidSessionLeavesEveryCompleteFramesetReadable) {
  const int cameras = 8, width = 320, height = 240;
  const std::string dir = (fs::temp_directory_path() / ("hullcap_kill_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  for (int round = 0; round < 2; ++round) {  // kill at a different moment each time
    const std::string out = dir + "/rec" + std::to_string(round);
    fs::create_directories(dir);
    // It would record for 30 s (scaled, as the wait below): long past the moment it is killed.
    const std::string seconds = std::to_string(30 * hullcap::testing::TimeScale());
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::execl(HULLCAP_TEST_RECORDER, HULLCAP_TEST_RECORDER, out.c_str(), std::to_string(cameras).c_str(),
              std::to_string(width).c_str(), std::to_string(height).c_str(), seconds.c_str(), (char*)nullptr);
      ::_exit(127);
    }
    ASSERT_GT(pid, 0);
    // Wait until it has recorded a while, then kill it without warning.
    const std::size_t target = 15 + 9 * std::size_t(round);
    const auto deadline = std::chrono::steady_clock::now() + hullcap::testing::Scaled(std::chrono::seconds(30));
    std::size_t seen = 0;
    while ((seen = IndexedFramesets(out, cameras)) < target && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(3 + round * 4));
    ASSERT_GE(seen, target) << "the recorder did not get going";
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

    const Recording rec = Recording::Open(out);
    EXPECT_EQ(rec.state(), "recording");  // it never finished
    EXPECT_GE(rec.FramesetCount(), int(seen));  // nothing indexed before the kill is lost
    std::printf("round %d: killed after %zu framesets were indexed; readable: %d; %s\n", round, seen,
                rec.FramesetCount(), rec.tail_note().empty() ? "index ended cleanly" : rec.tail_note().c_str());
    const RecordingCheckResult check = rec.Check();
    EXPECT_TRUE(check.ok()) << check.Summary();
    std::vector<std::uint8_t> raw, expected(FrameBytes(width, height, PixelFormat::kBayerRG8));
    for (int i = 0; i < rec.FramesetCount(); ++i)
      for (int c = 0; c < cameras; ++c) {
        if (rec.Frameset(i).state[std::size_t(c)] != SlotState::kFilled) continue;
        ASSERT_TRUE(rec.ReadRaw(i, c, &raw));
        BgrToRaw(testing::SyntheticFrame(c, std::uint64_t(rec.Frameset(i).seq) % 30, width, height),
                 PixelFormat::kBayerRG8, expected.data());
        ASSERT_EQ(raw, expected) << "frameset " << i << " camera " << c;
      }
    // And it converts to a session whose frames are all there.
    SessionExportOptions eo;
    eo.session_dir = out + "_session";
    eo.frameset_count = 5;
    const SessionExportResult ex = ExportSession(rec, eo);
    EXPECT_EQ(ex.frames_written + ex.frames_missing, 5 * cameras);
    EXPECT_TRUE(Session::Open(eo.session_dir).Check().frames_present == ex.frames_written);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap::capture
