#include "studio_app/distributed/unit_executor.h"

#include "studio_app/distributed/frame_ledger.h"

#include "common/atomic_file.h"
#include "common/disk_full_error.h"

#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

namespace hullcap::distributed {

namespace fs = std::filesystem;

namespace {
constexpr std::size_t kMaxProblems = 50;

void RemoveStaleTemporaries(const std::vector<std::string>& dirs) {
  for (const std::string& dir : dirs) RemoveLeftoverTemporaries(dir);
}
}  // namespace

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string HostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "?";
  return buf;
}

UnitExecutor::UnitExecutor(const std::vector<TaskFrames>& tasks, const RunOptions& options, RankStats* stats)
    : tasks_(tasks), options_(options), stats_(stats) {
  for (int t = 0; t < int(tasks.size()); ++t)
    for (int f : tasks[t].frames) units_.push_back({t, f});
}

bool UnitExecutor::CheckEarlier(int unit, FrameRecord* record) {
  if (options_.recompute) return false;
  const auto t0 = std::chrono::steady_clock::now();
  const WorkUnit& u = units_[unit];
  const FrameTask& task = tasks_[u.task].task;
  bool valid = false;
  if (!task.ledger_dir.empty()) {
    try {
      const std::string fp = task.fingerprint ? task.fingerprint(u.frame) : std::string();
      LedgerEntry e;
      if (CheckLedgerEntry(task, u.frame, fp, &e).empty() &&
          !(options_.recompute_flagged && e.status == FrameStatus::kFlagged)) {
        record->frame = u.frame;
        record->status = e.status;
        record->record_json = std::move(e.record_json);
        record->message = std::move(e.message);
        record->computed = false;
        valid = !task.is_valid || task.is_valid(u.frame, *record);
      }
    } catch (const std::exception&) {
      valid = false;  // an unreadable input or record: compute the frame, which reports the problem
    }
  }
  ++stats_->frames_checked;
  stats_->check_seconds += SecondsSince(t0);
  return valid;
}

std::string UnitExecutor::disk_full() const {
  std::lock_guard<std::mutex> lock(disk_mu_);
  return disk_full_;
}

FrameRecord UnitExecutor::Compute(int unit) {
  auto DiskFull = [this](const std::string& sentence) {
    std::lock_guard<std::mutex> lock(disk_mu_);
    if (disk_full_.empty()) disk_full_ = sentence;
  };
  auto AddSeconds = [this](double* field, double seconds) {
    std::lock_guard<std::mutex> lock(stats_mu_);
    *field += seconds;
  };
  const WorkUnit& u = units_[unit];
  const FrameTask& task = tasks_[u.task].task;
  FrameRecord rec;
  rec.frame = u.frame;
  rec.computed = true;
  const std::string what = task.stage + " frame " + std::to_string(u.frame);
  if (!disk_full().empty()) {
    rec.status = FrameStatus::kMissing;
    rec.message = what + " was not computed: the disk is full";
    return rec;
  }
  auto t0 = std::chrono::steady_clock::now();
  std::string fp;
  try {
    // Before run(): an input rewritten while the frame runs then invalidates the result.
    if (task.fingerprint) fp = task.fingerprint(u.frame);
  } catch (const std::exception& e) {
    rec.status = FrameStatus::kFailed;
    rec.message = what + ": cannot fingerprint its inputs: " + e.what();
    AddSeconds(&stats_->record_seconds, SecondsSince(t0));
    return rec;
  }
  AddSeconds(&stats_->record_seconds, SecondsSince(t0));

  t0 = std::chrono::steady_clock::now();
  FrameOutcome out;
  bool ran = false;
  try {
    if (!task.run) throw std::runtime_error("the stage has no per-frame function");
    out = task.run(u.frame);
    ran = true;
  } catch (const DiskFullError& e) {
    DiskFull(e.what());
    rec.status = FrameStatus::kFailed;
    rec.message = what + " failed: " + e.what();
  } catch (const std::exception& e) {
    rec.status = FrameStatus::kFailed;
    rec.message = what + " failed: " + e.what();
  }
  {
    std::lock_guard<std::mutex> lock(stats_mu_);
    stats_->compute_seconds += SecondsSince(t0);
    ++stats_->frames_computed;
  }
  if (!ran) return rec;
  if (out.status != FrameStatus::kOk && out.status != FrameStatus::kFlagged) {
    rec.status = FrameStatus::kFailed;
    rec.message = out.message.empty() ? what + " failed" : out.message;
    return rec;
  }

  t0 = std::chrono::steady_clock::now();
  try {
    const LedgerEntry entry = MakeLedgerEntry(task, u.frame, fp, out);
    if (!task.ledger_dir.empty()) WriteLedgerEntry(task.ledger_dir, entry);
    rec.status = entry.status;
    rec.record_json = entry.record_json;
    rec.message = entry.message;
  } catch (const DiskFullError& e) {
    DiskFull(e.what());
    rec.status = FrameStatus::kFailed;
    rec.message = what + ": " + e.what();
  } catch (const std::exception& e) {
    rec.status = FrameStatus::kFailed;
    rec.message = what + ": " + e.what();
  }
  AddSeconds(&stats_->record_seconds, SecondsSince(t0));
  return rec;
}

std::string FinishTasks(const std::vector<TaskFrames>& tasks, const std::vector<WorkUnit>& units,
                        std::vector<FrameRecord> records, RunSummary* summary) {
  summary->tasks.assign(tasks.size(), {});
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    summary->tasks[t].stage = tasks[t].task.stage;
    summary->tasks[t].records.reserve(tasks[t].frames.size());
  }
  for (std::size_t i = 0; i < units.size(); ++i) {
    FrameRecord& r = records[i];
    r.frame = units[i].frame;
    TaskSummary& ts = summary->tasks[units[i].task];
    switch (r.status) {
      case FrameStatus::kOk: (r.computed ? ts.computed : ts.reused)++; break;
      case FrameStatus::kFlagged:
        (r.computed ? ts.computed : ts.reused)++;
        ts.flagged++;
        break;
      case FrameStatus::kFailed:
        ts.failed++;
        if (ts.problems.size() < kMaxProblems) ts.problems.push_back(r.message);
        break;
      case FrameStatus::kMissing:
        ts.missing++;
        if (ts.problems.size() < kMaxProblems)
          ts.problems.push_back(ts.stage + " frame " + std::to_string(r.frame) + " was not computed");
        break;
    }
    ts.records.push_back(std::move(r));
  }
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    const FrameTask& task = tasks[t].task;
    const TaskSummary& ts = summary->tasks[t];
    if (ts.failed == 0 && ts.missing == 0) {
      std::vector<std::string> dirs = task.output_dirs;
      if (!task.ledger_dir.empty()) dirs.push_back(task.ledger_dir);
      RemoveStaleTemporaries(dirs);
    }
    if (!task.finish) continue;
    try {
      task.finish(summary->tasks[t].records);
    } catch (const DiskFullError& e) {
      throw DiskFullError("the " + task.stage + " stage could not write its summary: " + e.what());
    } catch (const std::exception& e) {
      return "the " + task.stage + " stage could not write its summary: " + e.what();
    }
  }
  return "";
}

ProgressReporter::ProgressReporter(const RunOptions& options, int total_units, int ranks)
    : options_(options), total_(total_units), ranks_(ranks) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void ProgressReporter::Line(const std::string& text) {
  if (options_.log)
    options_.log(text);
  else
    std::cerr << text << "\n";
}

void ProgressReporter::Start(int reused) {
  std::lock_guard<std::mutex> lock(mu_);
  reused_ = reused;
  start_ = last_ = std::chrono::steady_clock::now();
  if (options_.on_progress) options_.on_progress(0, total_ - reused);
  if (options_.progress_seconds <= 0) return;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%d of %d frames to compute (%d valid from an earlier run), %d rank%s", total_ - reused,
                total_, reused, ranks_, ranks_ == 1 ? "" : "s");
  Line(buf);
}

void ProgressReporter::Done(const FrameRecord& record) {
  std::lock_guard<std::mutex> lock(mu_);
  ++computed_;
  if (record.status == FrameStatus::kFlagged) ++flagged_;
  if (record.status == FrameStatus::kFailed) ++failed_;
  if (options_.on_progress) options_.on_progress(computed_, total_ - reused_);
  if (options_.progress_seconds <= 0) return;
  const int todo = total_ - reused_;
  if (SecondsSince(last_) < options_.progress_seconds && computed_ < todo) return;
  last_ = std::chrono::steady_clock::now();
  const double s = SecondsSince(start_);
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %d/%d frames computed (%d flagged, %d failed), %.1f s, %.2f frames/s", computed_,
                todo, flagged_, failed_, s, s > 0 ? computed_ / s : 0.0);
  Line(buf);
}

}  // namespace hullcap::distributed
