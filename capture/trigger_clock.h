// Which trigger a frame answers, from its timestamp. Thread-safe: the trigger thread records, the
// stream collector asks.
//
// Two kinds of clock:
//  - a regular grid (trigger k at epoch + k * period): a studio sync generator, or the simulated
//    studio whose cameras all expose on one grid; a frame belongs to the nearest grid instant;
//  - issued triggers (software triggering): the host records the time of every trigger before
//    sending it; a frame belongs to the latest trigger at or before its host arrival time.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>

namespace hullcap::capture {

class TriggerClock {
 public:
  TriggerClock() = default;
  // Makes this a grid clock; the epoch may be set later (SetEpochOnce) by the first frame.
  void ResetGrid(double period_ns);
  // Makes this an issued-trigger clock remembering the last `history` trigger times.
  void ResetIssued(std::size_t history = 4096);

  // Grid: fixes the epoch if it is not set yet (the first caller wins); returns the epoch.
  std::uint64_t SetEpochOnce(std::uint64_t epoch_ns);
  bool has_epoch() const;

  // Issued: records trigger `seq` (0, 1, ...) sent at host time `time_ns`; returns its seq.
  std::int64_t RecordTrigger(std::uint64_t time_ns);
  std::int64_t triggers_issued() const;

  // The trigger a frame with this timestamp answers, or -1 (before the first trigger / no epoch).
  std::int64_t SeqFor(std::uint64_t timestamp_ns) const;
  // Grid time of trigger `seq` (grid clocks), or its recorded time (issued clocks; 0 if unknown).
  std::uint64_t TimeOf(std::int64_t seq) const;
  double period_ns() const { return period_ns_.load(); }
  bool is_grid() const { return grid_.load(); }

 private:
  // The grid is read by every camera's stream thread for every frame: lock-free (the epoch is
  // published once; 0 means "not yet"). Issued triggers use the mutex.
  mutable std::mutex mutex_;
  std::atomic<bool> grid_{true};
  std::atomic<double> period_ns_{1e9 / 30.0};
  std::atomic<std::uint64_t> epoch_ns_{0};
  std::size_t history_ = 4096;
  std::deque<std::uint64_t> issued_;  // times of triggers first_issued_ .. first_issued_ + size - 1
  std::int64_t first_issued_ = 0;
  std::int64_t next_seq_ = 0;
};

// The start of the frame period that `timestamp_ns` falls in, on a grid of whole multiples of
// `period_us` microseconds of the same clock (how a free-running fake camera schedules its frames);
// `timestamp_ns` unchanged when period_us is 0.
std::uint64_t FramePeriodStart(std::uint64_t timestamp_ns, std::uint32_t period_us);

}  // namespace hullcap::capture
