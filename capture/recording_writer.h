// Writes a raw recording (capture/recording_format.h): sensor data straight to one append-only file
// per camera, an index entry after each frameset, no image encoding on the hot path.
//
// Crash-safe by ordering: a frameset's records are written before its index entry, so a killed
// recorder loses at most the framesets in flight. A full disk (ENOSPC) or another I/O error stops
// the writer cleanly: the partial record is cut off, a small reserve file is released so the final
// metadata still fits, and every frameset indexed before stays readable.
#pragma once

#include "capture/recording_format.h"

#include <sys/types.h>
#include <sys/uio.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace hullcap {
struct Rig;
}

namespace hullcap::capture {

// The system calls of the writer's hot path, replaceable to inject failures in tests.
class RecordingFileOps {
 public:
  virtual ~RecordingFileOps() = default;
  virtual ssize_t Writev(int fd, const struct iovec* iov, int count);  // like ::writev
  virtual int Fdatasync(int fd);
  virtual int Ftruncate(int fd, off_t length);
};

enum class FsyncPolicy {
  kNone,          // the page cache only: survives a killed recorder, not a power cut
  kInterval,      // a background thread fdatasyncs the camera files, then the index, every `fsync_interval_s`
  kEveryFrameset  // fdatasync the records, then the index entry, for every frameset (slow)
};
const char* FsyncPolicyName(FsyncPolicy p);  // "none", "interval", "every_frameset"
bool ParseFsyncPolicy(const std::string& name, FsyncPolicy* out);

struct RecordingWriterOptions {
  FsyncPolicy fsync = FsyncPolicy::kInterval;
  double fsync_interval_s = 2.0;
  std::size_t reserve_bytes = 1 << 20;  // released when the disk fills, so stats.json still fits
  RecordingFileOps* file_ops = nullptr;  // nullptr = the real system calls
  std::string Check() const;
};

// What recording.json says besides the cameras.
struct RecordingInfo {
  double fps = 30.0;
  std::string source = "devices";  // "devices", "simulated", "session"
  std::string grouping = "timestamp";
  std::string kind = "performance";  // session kind on conversion
  std::string extra_json = "{}";     // further top-level fields (a JSON object's text)
};

struct FrameToWrite {
  SlotState state = SlotState::kMissing;  // only kFilled frames carry data
  const std::uint8_t* data = nullptr;     // PayloadBytes() of the camera
  std::uint64_t camera_timestamp_ns = 0;
  std::uint64_t system_timestamp_ns = 0;
  std::uint64_t frame_id = 0;
};

struct FramesetToWrite {
  std::int64_t seq = 0;
  std::uint64_t timestamp_ns = 0;
  std::uint64_t spread_ns = 0;
  std::vector<FrameToWrite> frames;  // one per camera, in recording order
};

enum class WriteStatus { kOk, kDiskFull, kIoError };

class RecordingWriter {
 public:
  // Creates the recording folder (it must not hold a recording yet), the camera files, rig.json,
  // recording.json and `extra_files` (relative path -> contents). Throws InputError when it cannot.
  RecordingWriter(const std::string& dir, const Rig& rig, const std::vector<RecordingCamera>& cameras,
                  const RecordingInfo& info, const RecordingWriterOptions& options = {},
                  const std::vector<std::pair<std::string, std::string>>& extra_files = {});
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Appends a frameset. After a failure every further call returns the same status; error() says why.
  WriteStatus Write(const FramesetToWrite& frameset);
  // Flushes per the policy, writes stats.json and marks recording.json with `stop_reason`
  // ("complete", "disk full", ...). Safe to call after a failed Write.
  void Finish(const std::string& stats_json, const std::string& stop_reason);

  const std::string& dir() const { return dir_; }
  const std::string& error() const { return error_; }
  WriteStatus status() const { return status_; }
  std::uint64_t framesets_written() const { return framesets_; }
  std::uint64_t bytes_written() const { return bytes_; }

 private:
  WriteStatus Fail(WriteStatus s, const std::string& what, int err);
  bool WriteAll(int fd, struct iovec* iov, int count, std::size_t total, int* err);
  void SyncAll();
  void SyncLoop();
  void StopSyncer();
  void WriteRecordingJson(const std::string& state);

  std::string dir_;
  std::vector<RecordingCamera> cameras_;
  RecordingInfo info_;
  RecordingWriterOptions options_;
  RecordingFileOps default_ops_;
  RecordingFileOps* ops_ = nullptr;
  std::vector<int> fds_;
  std::vector<std::uint32_t> records_;  // records written per camera
  std::vector<std::size_t> record_bytes_;
  int index_fd_ = -1;
  std::vector<std::uint8_t> entry_;
  std::vector<std::uint8_t> padding_;
  std::uint64_t framesets_ = 0;
  std::uint64_t bytes_ = 0;
  // kInterval: syncing can take a second when much is dirty; a thread of its own does it, so
  // the writer (and through it the cameras' buffers) never waits for the disk.
  std::thread syncer_;
  std::mutex sync_mutex_;
  std::condition_variable sync_cv_;
  bool stop_sync_ = false;
  std::atomic<int> sync_error_{0};
  WriteStatus status_ = WriteStatus::kOk;
  std::string error_;
  bool finished_ = false;
};

}  // namespace hullcap::capture
