// Progress display for long commands: a bar redrawn in place on a terminal, and a line every 10%
// when the output is a file or a pipe (CI logs stay short). Thread-safe.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace hullcap::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool enabled = true);
  ~ProgressBar();
  void Update(long long done, long long total);
  // Ends the bar with a final line (idempotent).
  void Finish();

 private:
  std::string label_;
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  int last_decile_ = -1;
  long long last_done_ = 0, last_total_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace hullcap::app
