#include "studio_app/app_progress.h"

#include <unistd.h>

#include <cstdio>

namespace hullcap::app {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled), tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(long long done, long long total) {
  if (!enabled_ || total <= 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  last_done_ = done;
  last_total_ = total;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = double(done) / double(total);
  if (tty_) {
    if (done < total && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    const int width = 30, fill = int(frac * width + 0.5);
    const double eta = done > 0 ? elapsed * (total - done) / done : 0.0;
    std::fprintf(stderr, "\r%-10s [%.*s%*s] %5.1f%% %lld/%lld  %.1fs elapsed, %.1fs left ", label_.c_str(), fill,
                 "==============================", width - fill, "", 100.0 * frac, done, total, elapsed, eta);
    std::fflush(stderr);
  } else {
    const int decile = int(frac * 10.0);
    if (decile == last_decile_) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %3d%% (%lld/%lld) after %.1fs\n", label_.c_str(), decile * 10, done, total, elapsed);
  }
}

void ProgressBar::Finish() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (tty_ && last_total_ > 0) std::fprintf(stderr, "\n");
}

}  // namespace hullcap::app
