// A one-item hand-off from a producer that must never wait (the live pipeline's track thread) to a
// consumer that samples at its own rate (the live window's timer): Put() replaces what is there, so
// the newest item wins and the ones the consumer had no time for are simply overwritten.
#pragma once

#include <mutex>
#include <optional>
#include <utility>

namespace hullcap::live {

template <class T>
class LatestSlot {
 public:
  // Stores `item`, replacing an item not taken yet. Holds the lock only for a move: the replaced
  // item is destroyed after it is released.
  void Put(T item) {
    std::optional<T> old;
    {
      std::lock_guard<std::mutex> lock(mu_);
      old = std::move(item_);
      item_ = std::move(item);
      ++puts_;
      if (old) ++overwritten_;
    }
  }
  // The newest item, and the slot empty again; nullopt when nothing came since the last Take().
  std::optional<T> Take() {
    std::lock_guard<std::mutex> lock(mu_);
    std::optional<T> out = std::move(item_);
    item_.reset();
    return out;
  }
  long long puts() const {
    std::lock_guard<std::mutex> lock(mu_);
    return puts_;
  }
  // Items replaced before they were taken (the consumer was slower than the producer).
  long long overwritten() const {
    std::lock_guard<std::mutex> lock(mu_);
    return overwritten_;
  }

 private:
  mutable std::mutex mu_;
  std::optional<T> item_;
  long long puts_ = 0, overwritten_ = 0;
};

}  // namespace hullcap::live
