#include "capture/frameset_assembler.h"

#include "common/input_error.h"

#include <algorithm>
#include <cmath>

namespace hullcap::capture {

const char* SlotStateName(SlotState s) {
  switch (s) {
    case SlotState::kMissing: return "missing";
    case SlotState::kFilled: return "ok";
    case SlotState::kFailed: return "failed";
  }
  return "missing";
}

const char* RejectionName(Rejection r) {
  switch (r) {
    case Rejection::kLate: return "late";
    case Rejection::kDuplicate: return "duplicate";
    case Rejection::kOffGrid: return "off-grid";
    case Rejection::kBadCamera: return "bad camera index";
    case Rejection::kNoTrigger: return "no trigger";
  }
  return "late";
}

bool AssembledFrameset::Complete() const {
  return std::all_of(state.begin(), state.end(), [](SlotState s) { return s == SlotState::kFilled; });
}

std::vector<int> AssembledFrameset::MissingCameras() const {
  std::vector<int> out;
  for (int c = 0; c < int(state.size()); ++c)
    if (state[c] != SlotState::kFilled) out.push_back(c);
  return out;
}

std::string AssemblerOptions::Check() const {
  if (camera_count < 1) return "camera_count must be at least 1";
  if (!(period_ns > 0)) return "period_ns must be positive";
  if (!(window > 0 && window <= 0.5)) return "window must be in (0, 0.5]";
  if (timeout_ns == 0) return "timeout_ns must be positive";
  if (max_open < 1) return "max_open must be at least 1";
  return "";
}

std::uint64_t FrameIdGap(std::uint64_t previous, std::uint64_t current) {
  if (current > previous) return current - previous - 1;
  const bool sixteen_bit = previous <= 0xFFFF && current <= 0xFFFF;
  if (sixteen_bit && previous - current > 0x8000) {
    // Wrapped: ids previous+1 .. 65535 and 0 .. current-1 were skipped; id 0 is reserved on GigE
    // Vision 1.x, so a wrap to 1 is no loss.
    const std::uint64_t skipped = (0xFFFF - previous) + current;  // counts id 0 as one of them
    return current >= 1 ? skipped - 1 : skipped;
  }
  return 0;  // same id or a restart: nothing to say about losses
}

FramesetAssembler::FramesetAssembler(const AssemblerOptions& options) : options_(options) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("frameset assembler: " + problem);
  const auto n = std::size_t(options.camera_count);
  counts_.resize(n);
  latest_seq_.assign(n, 0);
  has_latest_.assign(n, false);
  lost_.assign(n, false);
  last_id_.assign(n, 0);
  has_id_.assign(n, false);
}

std::int64_t FramesetAssembler::SeqOf(const FrameArrival& f, bool* off_grid, std::uint64_t* offset_ns) {
  *off_grid = false;
  *offset_ns = 0;
  if (options_.by_trigger) return f.trigger_seq;
  if (!anchored_) {
    anchored_ = true;
    anchor_seq_ = 0;
    anchor_ts_ = f.timestamp_ns;
    return 0;
  }
  const double d = double(std::int64_t(f.timestamp_ns - anchor_ts_)) / options_.period_ns;
  const double k = std::nearbyint(d);
  const double off = std::fabs(d - k);
  *offset_ns = std::uint64_t(off * options_.period_ns);
  if (off > options_.window) *off_grid = true;
  return anchor_seq_ + std::int64_t(k);
}

void FramesetAssembler::Add(const FrameArrival& f, std::vector<AssembledFrameset>* closed,
                            std::vector<RejectedFrame>* rejected) {
  if (f.camera < 0 || f.camera >= options_.camera_count) {
    if (rejected) rejected->push_back({f, Rejection::kBadCamera});
    return;
  }
  if (options_.by_trigger && f.trigger_seq < 0) {
    if (rejected) rejected->push_back({f, Rejection::kNoTrigger});
    return;
  }
  AssemblerCameraCounts& cnt = counts_[std::size_t(f.camera)];
  if (f.ok) {
    if (has_id_[std::size_t(f.camera)]) cnt.id_gaps += FrameIdGap(last_id_[std::size_t(f.camera)], f.frame_id);
    last_id_[std::size_t(f.camera)] = f.frame_id;
    has_id_[std::size_t(f.camera)] = true;
  }

  bool off_grid = false;
  std::uint64_t offset_ns = 0;
  const std::int64_t seq = SeqOf(f, &off_grid, &offset_ns);
  if (off_grid) {
    ++cnt.off_grid;
    if (rejected) rejected->push_back({f, Rejection::kOffGrid});
    return;
  }
  if (any_closed_ && seq <= last_closed_) {
    ++cnt.late;
    if (rejected) rejected->push_back({f, Rejection::kLate});
    return;
  }
  auto it = open_.find(seq);
  if (it == open_.end()) {
    AssembledFrameset fs;
    fs.seq = seq;
    fs.timestamp_ns = f.timestamp_ns;
    fs.opened_ns = f.arrival_ns;
    const auto n = std::size_t(options_.camera_count);
    fs.state.assign(n, SlotState::kMissing);
    fs.handle.assign(n, 0);
    fs.frame_timestamp_ns.assign(n, 0);
    fs.frame_id.assign(n, 0);
    it = open_.emplace(seq, std::move(fs)).first;
    if (!options_.by_trigger) {
      // Re-anchor on the newest frameset so clock drift never accumulates.
      anchor_seq_ = seq;
      anchor_ts_ = f.timestamp_ns;
    }
  }
  AssembledFrameset& fs = it->second;
  const auto c = std::size_t(f.camera);
  if (fs.state[c] != SlotState::kMissing) {
    ++cnt.duplicate;
    if (rejected) rejected->push_back({f, Rejection::kDuplicate});
    return;
  }
  fs.state[c] = f.ok ? SlotState::kFilled : SlotState::kFailed;
  fs.handle[c] = f.handle;
  fs.frame_timestamp_ns[c] = f.timestamp_ns;
  fs.frame_id[c] = f.frame_id;
  ++cnt.placed;
  if (!f.ok) ++cnt.failed;
  cnt.max_offset_ns = std::max(cnt.max_offset_ns, offset_ns);
  if (!has_latest_[c] || seq > latest_seq_[c]) latest_seq_[c] = seq;
  has_latest_[c] = true;
  CloseReady(f.arrival_ns, true, closed);
}

void FramesetAssembler::Advance(std::uint64_t now_ns, std::vector<AssembledFrameset>* closed) {
  CloseReady(now_ns, true, closed);
}

void FramesetAssembler::SetLost(int camera, std::vector<AssembledFrameset>* closed) {
  if (camera < 0 || camera >= options_.camera_count) return;
  lost_[std::size_t(camera)] = true;
  CloseReady(0, false, closed);
}

void FramesetAssembler::Flush(std::vector<AssembledFrameset>* closed) {
  while (!open_.empty()) CloseFront(closed);
}

void FramesetAssembler::CloseReady(std::uint64_t now_ns, bool use_now, std::vector<AssembledFrameset>* closed) {
  while (!open_.empty()) {
    const AssembledFrameset& fs = open_.begin()->second;
    bool ready = true;
    for (std::size_t c = 0; c < fs.state.size() && ready; ++c)
      if (fs.state[c] == SlotState::kMissing && !lost_[c] && !(has_latest_[c] && latest_seq_[c] > fs.seq))
        ready = false;
    if (!ready && use_now && now_ns >= fs.opened_ns && now_ns - fs.opened_ns >= options_.timeout_ns) ready = true;
    if (!ready && int(open_.size()) > options_.max_open) ready = true;
    if (!ready) return;
    CloseFront(closed);
  }
}

void FramesetAssembler::CloseFront(std::vector<AssembledFrameset>* closed) {
  auto it = open_.begin();
  AssembledFrameset fs = std::move(it->second);
  open_.erase(it);
  std::uint64_t lo = ~0ull, hi = 0;
  for (std::size_t c = 0; c < fs.state.size(); ++c) {
    if (fs.state[c] == SlotState::kMissing) {
      ++counts_[c].missing;
      continue;
    }
    lo = std::min(lo, fs.frame_timestamp_ns[c]);
    hi = std::max(hi, fs.frame_timestamp_ns[c]);
  }
  fs.spread_ns = hi >= lo ? hi - lo : 0;
  last_closed_ = fs.seq;
  any_closed_ = true;
  if (closed) closed->push_back(std::move(fs));
}

}  // namespace hullcap::capture
