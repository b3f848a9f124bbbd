#include "live/live_pipeline.h"

#include "common/input_error.h"
#include "live/bounded_queue.h"

#include <exception>
#include <stdexcept>

namespace hullcap::live {

namespace {
double MsSince(LiveClock::time_point t0, LiveClock::time_point t1) {
  return std::chrono::duration<double, std::milli>(t1 - t0).count();
}
}  // namespace

// A frame on its way through the stages.
struct LivePipeline::Work {
  LiveFrame out;
  Frameset frameset;         // released once keyed
  HullSurfaceFrame surface;  // what the tracker takes
};

struct LivePipeline::Queues {
  Queues(const LiveOptions& o)
      : input(std::size_t(o.input_capacity)),
        keyed(std::size_t(o.handoff_capacity)),
        carved(std::size_t(o.handoff_capacity)) {}
  BoundedQueue<Work> input, keyed, carved;
};

LivePipeline::LivePipeline(std::shared_ptr<const keying::KeyStage> key, std::shared_ptr<const CarveStage> carve,
                           std::shared_ptr<const TrackStage> track, const LiveOptions& options,
                           LiveFrameCallback on_frame)
    : key_(std::move(key)), carve_(std::move(carve)), track_(std::move(track)), options_(options),
      on_frame_(std::move(on_frame)) {
  if (const std::string err = options_.Check(); !err.empty()) throw InputError("live: " + err);
  if (!key_ || !carve_ || !track_) throw InputError("live: the pipeline needs the key, carve and track stages.");
  queues_ = std::make_unique<Queues>(options_);
  threads_.emplace_back([this] { KeyLoop(); });
  threads_.emplace_back([this] { CarveLoop(); });
  threads_.emplace_back([this] { TrackLoop(); });
}

LivePipeline::~LivePipeline() {
  try {
    Finish();
  } catch (...) {
    // Finish() already reported the callback's error to a caller that asked; a destructor must not throw.
  }
}

bool LivePipeline::Push(Frameset frameset, LiveClock::time_point captured) {
  return Push([&frameset] { return std::move(frameset); }, captured);
}

bool LivePipeline::Push(const std::function<Frameset()>& make, LiveClock::time_point captured) {
  Work w;
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (finished_) throw std::logic_error("live: a frameset was pushed after the pipeline finished");
    w.out.sequence = pushed_++;
    if (!started_) {
      started_ = true;
      start_ = LiveClock::now();
    }
    if (options_.when_full == WhenFull::kWait) {
      room_.wait(lock, [&] { return in_flight_ < options_.max_in_flight; });
    } else if (in_flight_ >= options_.max_in_flight || queues_->input.size() >= queues_->input.capacity()) {
      // Only this (source) thread adds frames, so room seen here is still there below.
      ++dropped_;
      return false;
    }
    ++in_flight_;  // before the queue sees it, so the track thread's decrement cannot come first
  }
  const auto give_back = [&] {
    std::lock_guard<std::mutex> lock(mu_);
    ++dropped_;
    --in_flight_;
  };
  try {
    w.frameset = make();
  } catch (...) {
    give_back();  // counted as dropped: every frameset handed in is processed or dropped
    throw;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (cameras_ == 0) {
      for (const FrameImage& c : w.frameset.cameras) {
        if (c.image.empty()) continue;
        if (cameras_++ == 0) width_ = c.image.cols, height_ = c.image.rows;
      }
    }
  }
  w.out.frame = w.frameset.frame;
  w.out.captured = captured;
  const bool taken = options_.when_full == WhenFull::kWait ? queues_->input.Push(std::move(w))
                                                            : queues_->input.TryPush(std::move(w));
  if (!taken) give_back();
  return taken;
}

void LivePipeline::KeyLoop() {
  while (std::optional<Work> w = queues_->input.Pop()) {
    const auto t0 = LiveClock::now();
    try {
      w->out.silhouettes = key_->Silhouettes(key_->Key(w->frameset));
    } catch (const std::exception& e) {
      w->out.problem = std::string("keying failed: ") + e.what();
    }
    if (options_.keep_images)
      w->out.images = std::make_shared<const Frameset>(std::move(w->frameset));
    w->frameset = Frameset{};  // the pipeline needs the images no further
    w->out.key_ms = MsSince(t0, LiveClock::now());
    queues_->keyed.Push(std::move(*w));
  }
  queues_->keyed.Close();
}

void LivePipeline::CarveLoop() {
  while (std::optional<Work> w = queues_->keyed.Pop()) {
    const auto t0 = LiveClock::now();
    HullSurfaceFrame& s = w->surface;
    s.frame = w->out.frame;
    s.problem = w->out.problem;
    if (s.problem.empty()) {
      try {
        w->out.hull = carve_->Carve(w->out.silhouettes);
        const CarveResult& r = w->out.hull.result;
        s.points = r.surface.points;
        s.normals = r.surface.normals;
        s.cut_faces = r.touched_faces;
        if (s.points.empty())
          s.problem = w->out.problem = "the hull of frame " + std::to_string(s.frame) + " is empty" +
                                       (r.reason.empty() ? "" : " (" + r.reason + ")");
      } catch (const std::exception& e) {
        s.problem = w->out.problem = std::string("carving failed: ") + e.what();
      }
    }
    w->out.hull.frame = w->out.frame;
    w->out.carve_ms = MsSince(t0, LiveClock::now());
    queues_->carved.Push(std::move(*w));
  }
  queues_->carved.Close();
}

void LivePipeline::TrackLoop() {
  BodyPose last_ok;
  bool have_last = false;
  FitWorkspace workspace;  // the fit's buffers, reused from frame to frame by this thread
  while (std::optional<Work> w = queues_->carved.Pop()) {
    const auto t0 = LiveClock::now();
    try {
      w->out.pose = track_->Track(w->surface, options_.from_previous && have_last ? &last_ok : nullptr, &workspace);
    } catch (const std::exception& e) {
      HullSurfaceFrame failed;
      failed.frame = w->out.frame;
      failed.problem = std::string("tracking failed: ") + e.what();
      w->out.pose = track_->Track(failed);
      w->out.problem = w->out.pose.fit.reason;
    }
    const auto t1 = LiveClock::now();
    // A frame that did not fit well is no start for the next: it starts from the template again.
    have_last = w->out.pose.fit.status == FitStatus::kOk;
    if (have_last) last_ok = w->out.pose.fit.pose;
    w->out.flagged = !have_last;
    w->out.track_ms = MsSince(t0, t1);
    w->out.latency_ms = MsSince(w->out.captured, t1);
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++processed_;
      --in_flight_;
      flagged_ += w->out.flagged;
      latency_ms_.push_back(w->out.latency_ms);
      key_ms_.push_back(w->out.key_ms);
      carve_ms_.push_back(w->out.carve_ms);
      track_ms_.push_back(w->out.track_ms);
      end_ = t1;
    }
    room_.notify_one();
    if (on_frame_) {
      try {
        on_frame_(w->out);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mu_);
        if (callback_error_.empty())
          callback_error_ = "live: the per-frame callback failed at frame " + std::to_string(w->out.frame) + ": " + e.what();
      }
    }
  }
}

LiveResult LivePipeline::Finish() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_) {
      if (!callback_error_.empty()) throw std::runtime_error(callback_error_);
      return final_;
    }
    finished_ = true;
  }
  queues_->input.Close();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  std::lock_guard<std::mutex> lock(mu_);
  final_ = Figures(LiveClock::now());
  done_ = true;
  if (!callback_error_.empty()) throw std::runtime_error(callback_error_);
  return final_;
}

LiveResult LivePipeline::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return done_ ? final_ : Figures(LiveClock::now());
}

LiveResult LivePipeline::Figures(LiveClock::time_point end) const {
  LiveResult r;
  r.frames_in = int(pushed_);
  r.frames_processed = processed_;
  r.frames_dropped = dropped_;
  r.frames_flagged = flagged_;
  r.duration_s = started_ ? std::chrono::duration<double>(end - start_).count() : 0;
  r.fps = r.duration_s > 0 ? processed_ / r.duration_s : 0;
  r.latency_ms = Summarise(latency_ms_);
  r.key_ms = Summarise(key_ms_);
  r.carve_ms = Summarise(carve_ms_);
  r.track_ms = Summarise(track_ms_);
  r.cameras = cameras_;
  r.width = width_;
  r.height = height_;
  r.voxel_size = carve_->options().carve.voxel_size;
  return r;
}

}  // namespace hullcap::live
