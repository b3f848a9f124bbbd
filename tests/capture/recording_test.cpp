#include "capture/crc32c.h"
#include "capture/recording_reader.h"
#include "capture/recording_writer.h"

#include "namespace_runner.h"
#include "common/input_error.h"
#include "test_rig.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

namespace hullcap::capture {
namespace {
namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hullcap_rec_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

std::vector<RecordingCamera> CamerasOf(const Rig& rig, PixelFormat f) {
  std::vector<RecordingCamera> v;
  for (const Camera& c : rig.cameras) v.push_back({c.name, c.serial, c.width, c.height, f});
  return v;
}

// Deterministic contents: camera c, frameset k.
std::vector<std::uint8_t> Payload(const RecordingCamera& cam, int c, std::int64_t k) {
  std::vector<std::uint8_t> v(cam.PayloadBytes());
  std::mt19937 rng(std::uint32_t(c * 1000 + k));
  for (auto& b : v) b = std::uint8_t(rng());
  return v;
}

// Which slots of frameset k are not filled (a fixed pattern with missing and failed frames).
SlotState StateOf(int c, std::int64_t k) {
  if ((k + c) % 7 == 3) return SlotState::kMissing;
  if ((k * 3 + c) % 11 == 5) return SlotState::kFailed;
  return SlotState::kFilled;
}

struct Written {
  std::vector<std::vector<std::vector<std::uint8_t>>> data;  // [frameset][camera]
};

WriteStatus WriteFramesets(RecordingWriter& w, const std::vector<RecordingCamera>& cams, int n, Written* out,
                           std::int64_t seq0 = 100) {
  WriteStatus st = WriteStatus::kOk;
  for (int k = 0; k < n && st == WriteStatus::kOk; ++k) {
    FramesetToWrite f;
    f.seq = seq0 + k * (k == 5 ? 2 : 1);  // a gap in sequence numbers is allowed
    f.timestamp_ns = 1'000'000'000ull + std::uint64_t(k) * 33'333'333ull;
    f.spread_ns = std::uint64_t(k) * 1000;
    std::vector<std::vector<std::uint8_t>> data(cams.size());
    for (std::size_t c = 0; c < cams.size(); ++c) {
      FrameToWrite fr;
      fr.state = StateOf(int(c), k);
      if (fr.state == SlotState::kFilled) {
        data[c] = Payload(cams[c], int(c), k);
        fr.data = data[c].data();
      }
      fr.camera_timestamp_ns = f.timestamp_ns + c;
      fr.system_timestamp_ns = f.timestamp_ns + 1'000'000 + c;
      fr.frame_id = std::uint64_t(65530 + k) & 0xFFFF;
      f.frames.push_back(fr);
    }
    st = w.Write(f);
    if (st == WriteStatus::kOk && out) out->data.push_back(std::move(data));
  }
  return st;
}

void ExpectMatches(const Recording& r, const std::vector<RecordingCamera>& cams, const Written& w, int n) {
  ASSERT_EQ(r.FramesetCount(), n);
  std::vector<std::uint8_t> raw;
  for (int k = 0; k < n; ++k) {
    const RecordingFrameset& f = r.Frameset(k);
    for (std::size_t c = 0; c < cams.size(); ++c) {
      ASSERT_EQ(f.state[c], StateOf(int(c), k)) << "frameset " << k << " camera " << c;
      RecordedFrameInfo info;
      std::string err;
      const bool ok = r.ReadRaw(k, int(c), &raw, &info, &err);
      if (f.state[c] != SlotState::kFilled) {
        EXPECT_FALSE(ok);
        EXPECT_NE(err.find(cams[c].name), std::string::npos);  // names the camera
        continue;
      }
      ASSERT_TRUE(ok) << err;
      EXPECT_EQ(raw, w.data[std::size_t(k)][c]) << "frameset " << k << " camera " << c;
      EXPECT_EQ(info.seq, f.seq);
      EXPECT_EQ(info.camera_timestamp_ns, f.timestamp_ns + c);
    }
  }
}

TEST(Recording, WritesAndReadsBackEveryFrameExactly) {
  const Rig rig = testing::SmallRig(4, 64, 48);
  for (PixelFormat pf : {PixelFormat::kBayerRG8, PixelFormat::kRGB8, PixelFormat::kMono8}) {
    const auto cams = CamerasOf(rig, pf);
    const std::string dir = FreshDir(std::string("rt_") + PixelFormatName(pf));
    Written w;
    {
      RecordingInfo info;
      info.fps = 25;
      info.source = "simulated";
      RecordingWriter writer(dir, rig, cams, info, {}, {{"capture_profile.json", "{}\n"}});
      ASSERT_EQ(WriteFramesets(writer, cams, 20, &w), WriteStatus::kOk);
      EXPECT_EQ(writer.framesets_written(), 20u);
      writer.Finish("{\"seconds\": 1}", "complete");
    }
    const Recording r = Recording::Open(dir);
    EXPECT_EQ(r.state(), "complete");
    EXPECT_EQ(r.fps(), 25);
    EXPECT_EQ(r.source(), "simulated");
    EXPECT_EQ(r.rig().CameraCount(), 4);
    EXPECT_EQ(r.tail_note(), "");
    EXPECT_NE(r.StatsJson().find("seconds"), std::string::npos);
    EXPECT_EQ(r.Frameset(6).seq, 100 + 6);
    EXPECT_EQ(r.Frameset(5).seq, 110);
    EXPECT_TRUE(fs::exists(fs::path(dir) / "capture_profile.json"));
    EXPECT_FALSE(fs::exists(fs::path(dir) / ".reserve"));
    ExpectMatches(r, cams, w, 20);
    const RecordingCheckResult check = r.Check();
    EXPECT_TRUE(check.ok()) << check.Summary();
    EXPECT_EQ(check.frames_verified, check.frames);
    fs::remove_all(dir);
  }
}

TEST(Recording, RefusesToOverwriteARecording) {
  const Rig rig = testing::SmallRig(2, 32, 24);
  const auto cams = CamerasOf(rig, PixelFormat::kMono8);
  const std::string dir = FreshDir("overwrite");
  { RecordingWriter w(dir, rig, cams, {}); }
  EXPECT_THROW(RecordingWriter(dir, rig, cams, {}), InputError);
  fs::remove_all(dir);
  EXPECT_THROW(Recording::Open(dir), InputError);
}

// Logs every write the recorder makes (file and size after it), to replay crashes at any point.
class LoggingOps : public RecordingFileOps {
 public:
  struct Step {
    std::string file;
    off_t size_before;
    off_t size_after;
  };
  std::vector<Step> steps;
  ssize_t Writev(int fd, const struct iovec* iov, int count) override {
    const off_t before = ::lseek(fd, 0, SEEK_CUR);
    const ssize_t w = ::writev(fd, iov, count);
    char path[4096];
    const ssize_t n = ::readlink(("/proc/self/fd/" + std::to_string(fd)).c_str(), path, sizeof path - 1);
    path[n > 0 ? n : 0] = '\0';
    if (w > 0) steps.push_back({path, before, before + w});
    return w;
  }
};

TEST(Recording, AKilledRecorderLeavesEveryFinishedFramesetReadable) {
  // Replays a crash after every write and in the middle of every write: the reader must return
  // exactly the framesets whose index entry was complete, all of them intact.
  const Rig rig = testing::SmallRig(4, 64, 48);
  const auto cams = CamerasOf(rig, PixelFormat::kBayerRG8);
  const std::string dir = FreshDir("crash");
  LoggingOps ops;
  Written w;
  const int n = 8;
  {
    RecordingWriterOptions o;
    o.file_ops = &ops;
    o.fsync = FsyncPolicy::kNone;
    RecordingWriter writer(dir, rig, cams, {}, o);
    ASSERT_EQ(WriteFramesets(writer, cams, n, &w), WriteStatus::kOk);
    // No Finish(): the process "dies" here; recording.json still says "recording".
  }
  std::map<std::string, off_t> final_size;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) final_size[fs::canonical(e.path()).string()] = off_t(e.file_size());
  const std::string index = fs::canonical(fs::path(dir) / "index.bin").string();
  int cases = 0;
  for (std::size_t i = 0; i < ops.steps.size(); ++i) {
    for (int part = 0; part < 3; ++part) {  // before, in the middle of, and after write i
      std::map<std::string, off_t> size;
      for (const auto& [file, s] : final_size) size[file] = s;
      for (const auto& st : ops.steps) size[st.file] = std::min(size[st.file], st.size_before);  // nothing written yet
      int complete_entries = 0;
      for (std::size_t j = 0; j <= i; ++j) {
        const auto& st = ops.steps[j];
        const off_t end = j < i || part == 2 ? st.size_after : part == 1 ? (st.size_before + st.size_after) / 2 : st.size_before;
        size[st.file] = end;
        if (st.file == index && end == st.size_after) ++complete_entries;
      }
      const std::string copy = dir + "_copy";
      fs::remove_all(copy);
      fs::copy(dir, copy, fs::copy_options::recursive);
      for (const auto& [file, s] : size) {
        const fs::path rel = fs::relative(file, fs::canonical(dir));
        fs::resize_file(fs::path(copy) / rel, std::uintmax_t(s));
      }
      const Recording r = Recording::Open(copy);
      ASSERT_EQ(r.FramesetCount(), complete_entries) << "crash at write " << i << " part " << part;
      EXPECT_EQ(r.state(), "recording");
      ExpectMatches(r, cams, w, complete_entries);
      const RecordingCheckResult check = r.Check();
      ASSERT_TRUE(check.ok()) << check.Summary() << " at write " << i << " part " << part;
      if (part == 1 && ops.steps[i].file == index) {
        EXPECT_NE(r.tail_note(), "");
      }
      ++cases;
    }
  }
  EXPECT_GT(cases, 3 * n * 4);
  fs::remove_all(dir);
  fs::remove_all(dir + "_copy");
}

TEST(Recording, DamageIsDetectedAndNamed) {
  const Rig rig = testing::SmallRig(2, 64, 48);
  const auto cams = CamerasOf(rig, PixelFormat::kMono8);
  const std::string dir = FreshDir("damage");
  {
    RecordingWriter writer(dir, rig, cams, {});
    ASSERT_EQ(WriteFramesets(writer, cams, 6, nullptr), WriteStatus::kOk);
    writer.Finish("", "complete");
  }
  // Flip one byte of camera 0's image in frameset 1 (record 1: frameset 0's slot 0 is filled).
  {
    std::fstream f((fs::path(dir) / "cameras" / (cams[0].name + ".raw")).string(),
                   std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(kRawFileHeaderBytes + RecordBytes(cams[0].PayloadBytes()) + kRecordHeaderBytes + 77));
    f.put('\x5a' ^ char(Payload(cams[0], 0, 1)[77]));
  }
  Recording r = Recording::Open(dir);
  const RecordingCheckResult check = r.Check();
  ASSERT_EQ(check.issues.size(), 1u);
  EXPECT_EQ(check.issues[0].frameset, 1);
  EXPECT_NE(check.issues[0].Describe().find(cams[0].name), std::string::npos);
  EXPECT_NE(check.issues[0].Describe().find("checksum"), std::string::npos);
  // Damage to an index entry ends the index there.
  {
    std::fstream f((fs::path(dir) / "index.bin").string(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(kIndexHeaderBytes + 3 * IndexEntryBytes(2) + 10));
    f.put('\x01');
  }
  r = Recording::Open(dir);
  EXPECT_EQ(r.FramesetCount(), 3);
  EXPECT_NE(r.tail_note().find("entry 3"), std::string::npos);
  fs::remove_all(dir);
}

// Fails writes with ENOSPC once a byte budget is used, after writing what still fits.
class FullDiskOps : public RecordingFileOps {
 public:
  explicit FullDiskOps(std::size_t budget) : left_(budget) {}
  ssize_t Writev(int fd, const struct iovec* iov, int count) override {
    if (left_ == 0) {
      errno = ENOSPC;
      return -1;
    }
    std::size_t want = 0;
    for (int i = 0; i < count; ++i) want += iov[i].iov_len;
    if (want <= left_) {
      left_ -= want;
      return ::writev(fd, iov, count);
    }
    // A short write, as a filling disk does.
    std::vector<struct iovec> part;
    std::size_t room = left_;
    for (int i = 0; i < count && room > 0; ++i) {
      part.push_back({iov[i].iov_base, std::min(room, iov[i].iov_len)});
      room -= part.back().iov_len;
    }
    left_ = 0;
    return ::writev(fd, part.data(), int(part.size()));
  }

 private:
  std::size_t left_;
};

TEST(Recording, AFullDiskStopsCleanlyWithEverythingBeforeIntact) {
  const Rig rig = testing::SmallRig(4, 64, 48);
  const auto cams = CamerasOf(rig, PixelFormat::kBayerRG8);
  const std::size_t record = RecordBytes(cams[0].PayloadBytes());
  for (std::size_t budget : {record * 10 + 100, record * 13 + IndexEntryBytes(4) * 2 + 5, record * 3}) {
    const std::string dir = FreshDir("full");
    FullDiskOps ops(budget);
    RecordingWriterOptions o;
    o.file_ops = &ops;
    Written w;
    std::string error;
    std::uint64_t written = 0;
    {
      RecordingWriter writer(dir, rig, cams, {}, o);
      EXPECT_EQ(WriteFramesets(writer, cams, 30, &w), WriteStatus::kDiskFull);
      error = writer.error();
      written = writer.framesets_written();
      FramesetToWrite again;
      again.frames.resize(cams.size());
      EXPECT_EQ(writer.Write(again), WriteStatus::kDiskFull);  // stays stopped
      writer.Finish("{\"status\":\"disk full\"}", "disk full");
    }
    EXPECT_NE(error.find("full"), std::string::npos) << error;
    EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
    EXPECT_TRUE(error.find("camera") != std::string::npos || error.find("index entry") != std::string::npos) << error;
    EXPECT_NE(error.find("frameset"), std::string::npos) << error;
    EXPECT_NE(error.find(std::to_string(written) + " framesets"), std::string::npos) << error;
    const Recording r = Recording::Open(dir);
    EXPECT_EQ(r.state(), "disk full");
    ExpectMatches(r, cams, w, int(written));
    EXPECT_TRUE(r.Check().ok());
    EXPECT_EQ(r.tail_note(), "");  // the partial frameset was cut off
    // Camera files end at their last indexed record.
    for (std::size_t c = 0; c < cams.size(); ++c) {
      int records = 0;
      for (int k = 0; k < int(written); ++k) records += r.Frameset(k).state[c] == SlotState::kFilled;
      EXPECT_EQ(fs::file_size(fs::path(dir) / "cameras" / (cams[c].name + ".raw")),
                kRawFileHeaderBytes + std::size_t(records) * record);
    }
    fs::remove_all(dir);
  }
}

TEST(Recording, AFullTmpfsStopsTheWriterCleanly) {
  // A real full filesystem: a 3 MiB tmpfs in a private mount namespace.
  if (!testing::InTestNamespace()) {
    const std::string why = testing::NamespaceUnavailableReason("m");
    if (!why.empty()) GTEST_SKIP() << "skipped: " << why;
    EXPECT_EQ(testing::RunCurrentTestInNamespace("m"), 0);
    return;
  }
  const std::string mnt = FreshDir("tmpfs");
  fs::create_directories(mnt);
  ASSERT_EQ(::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=3m"), 0) << std::strerror(errno);
  const Rig rig = testing::SmallRig(4, 160, 120);
  const auto cams = CamerasOf(rig, PixelFormat::kRGB8);
  const std::string dir = mnt + "/rec";
  Written w;
  std::string error;
  std::uint64_t written = 0;
  {
    RecordingWriterOptions o;
    o.reserve_bytes = 64 << 10;
    RecordingWriter writer(dir, rig, cams, {}, o);
    EXPECT_EQ(WriteFramesets(writer, cams, 1000, &w), WriteStatus::kDiskFull);
    error = writer.error();
    written = writer.framesets_written();
    writer.Finish("{\"status\":\"disk full\"}", "disk full");
    EXPECT_EQ(writer.error().find("final metadata"), std::string::npos) << writer.error();  // the reserve made room
  }
  std::printf("tmpfs full after %llu framesets: %s\n", (unsigned long long)written, error.c_str());
  EXPECT_GT(written, 3u);
  EXPECT_LT(written, 1000u);
  EXPECT_NE(error.find("No space left on device"), std::string::npos) << error;
  {
    const Recording r = Recording::Open(dir);
    EXPECT_EQ(r.state(), "disk full");
    EXPECT_NE(r.StatsJson().find("disk full"), std::string::npos);
    ExpectMatches(r, cams, w, int(written));
    EXPECT_TRUE(r.Check().ok());
  }  // files closed: the tmpfs can go
  EXPECT_EQ(::umount(mnt.c_str()), 0) << std::strerror(errno);
  std::error_code ec;
  fs::remove_all(mnt, ec);
}

}  // namespace
}  // namespace hullcap::capture
