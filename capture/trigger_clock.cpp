#include "capture/trigger_clock.h"

#include <algorithm>
#include <cmath>

namespace hullcap::capture {

void TriggerClock::ResetGrid(double period_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  grid_ = true;
  period_ns_ = period_ns;
  epoch_ns_ = 0;
  issued_.clear();
}

void TriggerClock::ResetIssued(std::size_t history) {
  std::lock_guard<std::mutex> lock(mutex_);
  grid_ = false;
  history_ = std::max<std::size_t>(history, 2);
  issued_.clear();
  first_issued_ = 0;
  next_seq_ = 0;
}

std::uint64_t TriggerClock::SetEpochOnce(std::uint64_t epoch_ns) {
  std::uint64_t expected = 0;
  if (epoch_ns == 0) epoch_ns = 1;  // 0 marks "no epoch"
  epoch_ns_.compare_exchange_strong(expected, epoch_ns);
  return epoch_ns_.load();
}

bool TriggerClock::has_epoch() const { return epoch_ns_.load() != 0; }

std::int64_t TriggerClock::RecordTrigger(std::uint64_t time_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  issued_.push_back(time_ns);
  if (issued_.size() > history_) {
    issued_.pop_front();
    ++first_issued_;
  }
  return next_seq_++;
}

std::int64_t TriggerClock::triggers_issued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return next_seq_;
}

std::int64_t TriggerClock::SeqFor(std::uint64_t t) const {
  if (grid_) {
    const std::uint64_t epoch = epoch_ns_.load();
    if (epoch == 0) return -1;
    const double k = std::nearbyint(double(std::int64_t(t - epoch)) / period_ns_.load());
    return k < 0 ? -1 : std::int64_t(k);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  // Latest trigger at or before t.
  const auto it = std::upper_bound(issued_.begin(), issued_.end(), t);
  if (it == issued_.begin()) return -1;
  return first_issued_ + std::int64_t(it - issued_.begin()) - 1;
}

std::uint64_t TriggerClock::TimeOf(std::int64_t seq) const {
  if (grid_) {
    const std::uint64_t epoch = epoch_ns_.load();
    return epoch ? epoch + std::uint64_t(std::llround(double(seq) * period_ns_.load())) : 0;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (seq < first_issued_ || seq >= first_issued_ + std::int64_t(issued_.size())) return 0;
  return issued_[std::size_t(seq - first_issued_)];
}

std::uint64_t FramePeriodStart(std::uint64_t timestamp_ns, std::uint32_t period_us) {
  if (period_us == 0) return timestamp_ns;
  const std::uint64_t us = timestamp_ns / 1000;
  return (us - us % period_us) * 1000;
}

}  // namespace hullcap::capture
