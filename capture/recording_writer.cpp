#include "capture/recording_writer.h"

#include "capture/crc32c.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "rigs/rig.h"
#include "rigs/rig_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>

namespace hullcap::capture {
namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

ssize_t RecordingFileOps::Writev(int fd, const struct iovec* iov, int count) { return ::writev(fd, iov, count); }
int RecordingFileOps::Fdatasync(int fd) { return ::fdatasync(fd); }
int RecordingFileOps::Ftruncate(int fd, off_t length) { return ::ftruncate(fd, length); }

const char* FsyncPolicyName(FsyncPolicy p) {
  switch (p) {
    case FsyncPolicy::kNone: return "none";
    case FsyncPolicy::kInterval: return "interval";
    case FsyncPolicy::kEveryFrameset: return "every_frameset";
  }
  return "interval";
}

bool ParseFsyncPolicy(const std::string& name, FsyncPolicy* out) {
  for (FsyncPolicy p : {FsyncPolicy::kNone, FsyncPolicy::kInterval, FsyncPolicy::kEveryFrameset})
    if (name == FsyncPolicyName(p)) {
      *out = p;
      return true;
    }
  return false;
}

std::string RecordingWriterOptions::Check() const {
  if (fsync == FsyncPolicy::kInterval && !(fsync_interval_s > 0)) return "fsync_interval_s must be positive";
  return "";
}

namespace {
std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string ReservePath(const std::string& dir) { return (fs::path(dir) / ".reserve").string(); }

void WriteWhole(int fd, const void* data, std::size_t size, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t w = ::write(fd, p, size);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw InputError("cannot write '" + path + "': " + std::strerror(w < 0 ? errno : EIO));
    p += w;
    size -= std::size_t(w);
  }
}
}  // namespace

RecordingWriter::RecordingWriter(const std::string& dir, const Rig& rig, const std::vector<RecordingCamera>& cameras,
                                 const RecordingInfo& info, const RecordingWriterOptions& options,
                                 const std::vector<std::pair<std::string, std::string>>& extra_files)
    : dir_(dir), cameras_(cameras), info_(info), options_(options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("recording options: " + problem);
  if (cameras.empty()) throw InputError("cannot record '" + dir + "': no cameras");
  ops_ = options.file_ops ? options.file_ops : &default_ops_;
  std::error_code ec;
  if (fs::exists(fs::path(dir) / "recording.json", ec))
    throw InputError("'" + dir + "' already holds a recording; choose a new folder");
  fs::create_directories(fs::path(dir) / "cameras", ec);
  if (ec) throw InputError("cannot create the recording folder '" + dir + "': " + ec.message());

  // The reserve first: it is what makes a clean stop possible once the disk is full.
  if (options.reserve_bytes > 0) {
    const std::string rp = ReservePath(dir);
    const int fd = ::open(rp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError("cannot create '" + rp + "': " + std::strerror(errno));
    const int err = ::posix_fallocate(fd, 0, off_t(options.reserve_bytes));
    ::close(fd);
    if (err != 0) {
      ::unlink(rp.c_str());
      throw InputError("cannot record into '" + dir + "': " + std::strerror(err) + " (not even " +
                       std::to_string(options.reserve_bytes >> 10) + " KiB free)");
    }
  }

  SaveRig(rig, (fs::path(dir) / "rig.json").string());
  for (const auto& [rel, text] : extra_files) WriteFileAtomically((fs::path(dir) / rel).string(), text);

  padding_.assign(4096, 0);
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const RecordingCamera& cam = cameras[c];
    const std::string path = (fs::path(dir) / "cameras" / (cam.name + ".raw")).string();
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError("cannot create '" + path + "': " + std::strerror(errno));
    fds_.push_back(fd);
    std::vector<std::uint8_t> block(kRawFileHeaderBytes, 0);
    RawFileHeader h{};
    std::memcpy(h.magic, "HCRAW01", 8);
    h.header_bytes = std::uint32_t(kRawFileHeaderBytes);
    h.payload_bytes = std::uint32_t(cam.PayloadBytes());
    h.record_bytes = std::uint32_t(RecordBytes(cam.PayloadBytes()));
    h.width = std::uint32_t(cam.width);
    h.height = std::uint32_t(cam.height);
    h.pfnc = PfncCode(cam.format);
    h.camera_index = std::uint32_t(c);
    std::strncpy(h.camera_name, cam.name.c_str(), sizeof h.camera_name - 1);
    h.crc = Crc32c(&h, offsetof(RawFileHeader, crc));
    std::memcpy(block.data(), &h, sizeof h);
    WriteWhole(fd, block.data(), block.size(), path);
    record_bytes_.push_back(h.record_bytes);
  }
  records_.assign(cameras.size(), 0);

  const std::string index_path = (fs::path(dir) / "index.bin").string();
  index_fd_ = ::open(index_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (index_fd_ < 0) throw InputError("cannot create '" + index_path + "': " + std::strerror(errno));
  IndexHeader ih{};
  std::memcpy(ih.magic, "HCIDX01", 8);
  ih.header_bytes = std::uint32_t(kIndexHeaderBytes);
  ih.entry_bytes = std::uint32_t(IndexEntryBytes(int(cameras.size())));
  ih.camera_count = std::uint32_t(cameras.size());
  ih.crc = Crc32c(&ih, offsetof(IndexHeader, crc));
  WriteWhole(index_fd_, &ih, sizeof ih, index_path);
  entry_.assign(IndexEntryBytes(int(cameras.size())), 0);

  WriteRecordingJson("recording");
  if (options_.fsync == FsyncPolicy::kInterval) syncer_ = std::thread([this] { SyncLoop(); });
}

void RecordingWriter::SyncLoop() {
  std::unique_lock<std::mutex> lock(sync_mutex_);
  for (;;) {
    sync_cv_.wait_for(lock, std::chrono::duration<double>(options_.fsync_interval_s), [&] { return stop_sync_; });
    if (stop_sync_) return;
    lock.unlock();
    // Data before index, so a synced entry rarely points at unsynced records (the reader's
    // checksums catch the rest after a power cut).
    for (int fd : fds_)
      if (ops_->Fdatasync(fd) != 0 && errno != EINVAL) sync_error_ = errno;
    if (ops_->Fdatasync(index_fd_) != 0 && errno != EINVAL) sync_error_ = errno;
    lock.lock();
  }
}

void RecordingWriter::StopSyncer() {
  if (!syncer_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(sync_mutex_);
    stop_sync_ = true;
  }
  sync_cv_.notify_all();
  syncer_.join();
}

RecordingWriter::~RecordingWriter() {
  StopSyncer();
  for (int fd : fds_) ::close(fd);
  if (index_fd_ >= 0) ::close(index_fd_);
  ::unlink(ReservePath(dir_).c_str());
}

void RecordingWriter::WriteRecordingJson(const std::string& state) {
  ojson doc;
  doc["format"] = "hullcap-recording/1";
  doc["state"] = state;
  doc["rig"] = "rig.json";
  doc["fps"] = info_.fps;
  doc["source"] = info_.source;
  doc["grouping"] = info_.grouping;
  doc["kind"] = info_.kind;
  doc["created"] = UtcNow();
  doc["index"] = "index.bin";
  doc["fsync"] = FsyncPolicyName(options_.fsync);
  ojson cams = ojson::array();
  for (std::size_t c = 0; c < cameras_.size(); ++c)
    cams.push_back({{"name", cameras_[c].name},
                    {"serial", cameras_[c].serial},
                    {"width", cameras_[c].width},
                    {"height", cameras_[c].height},
                    {"pixel_format", PixelFormatName(cameras_[c].format)},
                    {"file", "cameras/" + cameras_[c].name + ".raw"},
                    {"record_bytes", record_bytes_.empty() ? 0 : record_bytes_[c]}});
  doc["cameras"] = cams;
  if (state != "recording") doc["framesets"] = framesets_;
  const ojson extra = ojson::parse(info_.extra_json.empty() ? "{}" : info_.extra_json);
  for (auto it = extra.begin(); it != extra.end(); ++it)
    if (!doc.contains(it.key())) doc[it.key()] = it.value();
  WriteFileAtomically((fs::path(dir_) / "recording.json").string(), doc.dump(2) + "\n", true);
}

bool RecordingWriter::WriteAll(int fd, struct iovec* iov, int count, std::size_t total, int* err) {
  std::size_t done = 0;
  int first = 0;
  while (done < total) {
    const ssize_t w = ops_->Writev(fd, iov + first, count - first);
    if (w < 0) {
      if (errno == EINTR) continue;
      *err = errno;
      return false;
    }
    if (w == 0) {
      *err = EIO;
      return false;
    }
    done += std::size_t(w);
    // Skip fully written pieces and advance into a partly written one.
    std::size_t left = std::size_t(w);
    while (first < count && left >= iov[first].iov_len) {
      left -= iov[first].iov_len;
      ++first;
    }
    if (first < count && left > 0) {
      iov[first].iov_base = static_cast<char*>(iov[first].iov_base) + left;
      iov[first].iov_len -= left;
    }
  }
  return true;
}

WriteStatus RecordingWriter::Fail(WriteStatus s, const std::string& what, int err) {
  status_ = s;
  ::unlink(ReservePath(dir_).c_str());  // room for the final metadata
  if (s == WriteStatus::kDiskFull)
    error_ = "the disk holding '" + dir_ + "' is full (" + std::strerror(err) + ") while writing " + what +
             "; recording stopped after " + std::to_string(framesets_) + " framesets, all of them intact";
  else
    error_ = "cannot write " + what + " in '" + dir_ + "' (" + std::strerror(err) + "); recording stopped after " +
             std::to_string(framesets_) + " framesets, all of them intact";
  return status_;
}

WriteStatus RecordingWriter::Write(const FramesetToWrite& f) {
  if (status_ != WriteStatus::kOk) return status_;
  if (const int e = sync_error_.load(); e != 0)
    return Fail(e == ENOSPC || e == EDQUOT ? WriteStatus::kDiskFull : WriteStatus::kIoError, "data to the disk (fdatasync)", e);
  if (f.frames.size() != cameras_.size()) throw std::logic_error("RecordingWriter::Write: one frame per camera expected");
  const auto n = cameras_.size();
  std::uint8_t* entry = entry_.data();
  IndexEntryHead head{kIndexMagic, std::uint32_t(n), f.seq, f.timestamp_ns, f.spread_ns};
  std::memcpy(entry, &head, sizeof head);
  std::vector<std::size_t> written;  // cameras with a record in this frameset (to roll back)
  written.reserve(n);
  for (std::size_t c = 0; c < n; ++c) {
    const FrameToWrite& fr = f.frames[c];
    IndexEntrySlot slot{kNoRecord, std::uint8_t(fr.state), {0, 0, 0}};
    if (fr.state == SlotState::kFilled) {
      const RecordingCamera& cam = cameras_[c];
      const std::size_t payload = cam.PayloadBytes();
      RecordHeader h{};
      h.magic = kRecordMagic;
      h.version = 1;
      h.seq = f.seq;
      h.camera_timestamp_ns = fr.camera_timestamp_ns;
      h.system_timestamp_ns = fr.system_timestamp_ns;
      h.frame_id = fr.frame_id;
      h.payload_bytes = std::uint32_t(payload);
      h.pfnc = PfncCode(cam.format);
      h.width = std::uint32_t(cam.width);
      h.height = std::uint32_t(cam.height);
      h.payload_crc = Crc32c(fr.data, payload);
      h.header_crc = Crc32c(&h, offsetof(RecordHeader, header_crc));
      const std::size_t pad = record_bytes_[c] - kRecordHeaderBytes - payload;
      struct iovec iov[3] = {{&h, sizeof h}, {const_cast<std::uint8_t*>(fr.data), payload}, {padding_.data(), pad}};
      int err = 0;
      if (!WriteAll(fds_[c], iov, pad ? 3 : 2, record_bytes_[c], &err)) {
        // Cut off this frameset's records, so the files end at the last indexed frameset.
        written.push_back(c);
        for (std::size_t w : written)
          ops_->Ftruncate(fds_[w], off_t(kRawFileHeaderBytes + std::size_t(records_[w]) * record_bytes_[w]));
        return Fail(err == ENOSPC || err == EDQUOT ? WriteStatus::kDiskFull : WriteStatus::kIoError,
                    "camera " + cam.name + "'s frame of frameset " + std::to_string(f.seq), err);
      }
      written.push_back(c);
      slot.record = records_[c];
      bytes_ += record_bytes_[c];
    }
    std::memcpy(entry + sizeof head + c * sizeof(IndexEntrySlot), &slot, sizeof slot);
  }
  if (options_.fsync == FsyncPolicy::kEveryFrameset)
    for (std::size_t c : written) ops_->Fdatasync(fds_[c]);

  IndexEntryTail tail{std::uint32_t(framesets_), 0};
  std::memcpy(entry + entry_.size() - sizeof tail, &tail, sizeof tail);
  tail.crc = Crc32c(entry, entry_.size() - sizeof(std::uint32_t));
  std::memcpy(entry + entry_.size() - sizeof tail, &tail, sizeof tail);
  struct iovec iov{entry, entry_.size()};
  int err = 0;
  if (!WriteAll(index_fd_, &iov, 1, entry_.size(), &err)) {
    ops_->Ftruncate(index_fd_, off_t(kIndexHeaderBytes + framesets_ * entry_.size()));
    for (std::size_t w : written)
      ops_->Ftruncate(fds_[w], off_t(kRawFileHeaderBytes + std::size_t(records_[w]) * record_bytes_[w]));
    return Fail(err == ENOSPC || err == EDQUOT ? WriteStatus::kDiskFull : WriteStatus::kIoError,
                "the index entry of frameset " + std::to_string(f.seq), err);
  }
  for (std::size_t c : written) ++records_[c];
  bytes_ += entry_.size();
  ++framesets_;
  if (options_.fsync == FsyncPolicy::kEveryFrameset) ops_->Fdatasync(index_fd_);
  return WriteStatus::kOk;
}

void RecordingWriter::SyncAll() {
  // Data before index, so a synced index entry never points at unsynced records.
  for (int fd : fds_) ops_->Fdatasync(fd);
  ops_->Fdatasync(index_fd_);
}

void RecordingWriter::Finish(const std::string& stats_json, const std::string& stop_reason) {
  if (finished_) return;
  finished_ = true;
  StopSyncer();
  if (options_.fsync != FsyncPolicy::kNone) SyncAll();
  for (int fd : fds_) ::close(fd);
  fds_.clear();
  if (index_fd_ >= 0) ::close(index_fd_);
  index_fd_ = -1;
  ::unlink(ReservePath(dir_).c_str());
  try {
    if (!stats_json.empty()) WriteFileAtomically((fs::path(dir_) / "stats.json").string(), stats_json + "\n", true);
    WriteRecordingJson(stop_reason);
  } catch (const InputError& e) {
    // The data is intact either way; say what could not be recorded about it.
    if (!error_.empty()) error_ += "; ";
    error_ += std::string("the final metadata could not be written: ") + e.what();
  }
}

}  // namespace hullcap::capture
