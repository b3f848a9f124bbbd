#include "studio_app/distributed/mpi_frame_runner.h"

#include "common/input_error.h"
#include "studio_app/distributed/frame_schedule.h"
#include "studio_app/distributed/thread_limit.h"
#include "studio_app/distributed/unit_executor.h"
#include "studio_app/distributed/wire_format.h"

#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <atomic>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <memory>
#include <thread>

namespace hullcap::distributed {

namespace {
constexpr int kTagRequest = 101;  // worker -> 0: give me a chunk (empty message)
constexpr int kTagRecords = 102;  // worker -> 0: records of frames it computed
constexpr int kTagDone = 103;     // worker -> 0: no more messages from me
constexpr int kTagChunk = 104;    // 0 -> worker: work-unit ids; none = stop

int g_thread_level = MPI_THREAD_SINGLE;

void FinalizeAtExit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

void EnsureMpi() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) {
    MPI_Query_thread(&g_thread_level);
    return;
  }
  // SERIALIZED: rank 0's coordinator thread makes every MPI call while the main thread computes.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &g_thread_level);
  std::atexit(FinalizeAtExit);
}

// Sleeps between polls of MPI requests, so that waiting ranks leave the cores to computing ones
// (Open MPI's blocking calls spin). Starts at 20 us, doubles up to `max_us`.
class Backoff {
 public:
  explicit Backoff(int max_us = 2000) : max_us_(max_us) {}
  void Sleep() {
    std::this_thread::sleep_for(std::chrono::microseconds(us_));
    us_ = std::min(us_ * 2, max_us_);
  }
  void Reset() { us_ = 20; }

 private:
  int us_ = 20;
  int max_us_;
};

void WaitPolitely(MPI_Request* request, MPI_Status* status = MPI_STATUS_IGNORE) {
  Backoff backoff;
  for (;;) {
    int done = 0;
    MPI_Test(request, &done, status);
    if (done) return;
    backoff.Sleep();
  }
}

// Sends that must stay alive until MPI has taken their bytes.
class PendingSends {
 public:
  void Send(std::string bytes, int dest, int tag, MPI_Comm comm) {
    auto p = std::make_unique<Item>();
    p->bytes = std::move(bytes);
    MPI_Isend(p->bytes.data(), int(p->bytes.size()), MPI_BYTE, dest, tag, comm, &p->request);
    items_.push_back(std::move(p));
    Reap();
  }
  void Reap() {
    while (!items_.empty()) {
      int done = 0;
      MPI_Test(&items_.front()->request, &done, MPI_STATUS_IGNORE);
      if (!done) break;
      items_.pop_front();
    }
  }
  void WaitAll() {
    for (auto& p : items_) WaitPolitely(&p->request);
    items_.clear();
  }

 private:
  struct Item {
    std::string bytes;
    MPI_Request request;
  };
  std::deque<std::unique_ptr<Item>> items_;
};

// Rank 0 receives every rank's bytes (its own included), indexed by rank.
std::vector<std::string> GatherBytes(const std::string& mine, int rank, int size, MPI_Comm comm) {
  int len = int(mine.size());
  std::vector<int> lens(rank == 0 ? size : 0);
  MPI_Request req;
  MPI_Igather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, comm, &req);
  WaitPolitely(&req);
  std::vector<int> displs(lens.size(), 0);
  int total = 0;
  for (std::size_t i = 0; i < lens.size(); ++i) displs[i] = total, total += lens[i];
  std::string all(std::size_t(total), '\0');
  MPI_Igatherv(mine.data(), len, MPI_BYTE, all.data(), lens.data(), displs.data(), MPI_BYTE, 0, comm, &req);
  WaitPolitely(&req);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < lens.size(); ++i) out.push_back(all.substr(std::size_t(displs[i]), std::size_t(lens[i])));
  return out;
}

std::string BroadcastBytes(std::string bytes, int rank, MPI_Comm comm) {
  int len = int(bytes.size());
  MPI_Request req;
  MPI_Ibcast(&len, 1, MPI_INT, 0, comm, &req);
  WaitPolitely(&req);
  if (rank != 0) bytes.assign(std::size_t(len), '\0');
  if (len > 0) {
    MPI_Ibcast(bytes.data(), len, MPI_BYTE, 0, comm, &req);
    WaitPolitely(&req);
  }
  return bytes;
}

// What rank 0 knows while frames are being computed; shared by its coordinator and main threads.
struct CoordinatorState {
  CoordinatorState(std::vector<int> todo_units, std::vector<FrameRecord> unit_records, int workers,
                   const RunOptions& o, ProgressReporter* reporter)
      : todo(std::move(todo_units)),
        schedule(int(todo.size()), workers, o.chunk_frames, o.max_chunk_frames),
        records(std::move(unit_records)),
        progress(reporter) {}
  const std::vector<int> todo;  // work-unit ids to compute, in order
  ChunkScheduler schedule;      // over indices into `todo`
  std::mutex mu;
  std::vector<FrameRecord> records;  // per work unit
  ProgressReporter* progress;

  std::vector<int> NextChunk(RankStats* stats) {
    const auto [b, e] = schedule.Next();
    if (b < e && stats) ++stats->chunks;
    return std::vector<int>(todo.begin() + b, todo.begin() + e);
  }
  void Store(int unit, FrameRecord record) {
    std::lock_guard<std::mutex> lock(mu);
    progress->Done(record);
    records[std::size_t(unit)] = std::move(record);
  }
};

// Serves chunk requests and collects records until every worker said it is done.
void Coordinate(CoordinatorState& state, int workers, MPI_Comm comm) {
  PendingSends sends;
  Backoff backoff(1000);
  int active = workers;
  std::string buf;
  while (active > 0) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm, &flag, &st);
    if (!flag) {
      sends.Reap();
      backoff.Sleep();
      continue;
    }
    backoff.Reset();
    int count = 0;
    MPI_Get_count(&st, MPI_BYTE, &count);
    buf.assign(std::size_t(count), '\0');
    MPI_Recv(buf.data(), count, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, comm, MPI_STATUS_IGNORE);
    switch (st.MPI_TAG) {
      case kTagRequest: sends.Send(EncodeInts(state.NextChunk(nullptr)), st.MPI_SOURCE, kTagChunk, comm); break;
      case kTagRecords:
        for (auto& [unit, rec] : DecodeUnitRecords(buf)) state.Store(unit, std::move(rec));
        break;
      case kTagDone: --active; break;
      default: throw std::runtime_error("an unexpected message (tag " + std::to_string(st.MPI_TAG) + ") arrived");
    }
  }
  sends.WaitAll();
}

// A worker rank: asks rank 0 for chunks and computes them; the next chunk is requested while the
// current one is being computed, so the reply is there when it is needed.
void Work(UnitExecutor& exec, const RunOptions& options, RankStats* stats, MPI_Comm comm) {
  PendingSends sends;
  struct Ask {
    MPI_Request send, recv;
    std::string reply;
  };
  const int max_chunk = options.chunk_frames > 0 ? options.chunk_frames : options.max_chunk_frames;
  auto ask = [&](Ask* a) {
    a->reply.assign(4 * std::size_t(max_chunk) + 4, '\0');
    MPI_Irecv(a->reply.data(), int(a->reply.size()), MPI_BYTE, 0, kTagChunk, comm, &a->recv);
    MPI_Isend(nullptr, 0, MPI_BYTE, 0, kTagRequest, comm, &a->send);
  };
  auto answer = [&](Ask* a) {
    const auto t0 = std::chrono::steady_clock::now();
    MPI_Status st;
    WaitPolitely(&a->recv, &st);
    WaitPolitely(&a->send);
    stats->wait_seconds += SecondsSince(t0);
    int count = 0;
    MPI_Get_count(&st, MPI_BYTE, &count);
    a->reply.resize(std::size_t(count));
    return DecodeInts(a->reply);
  };
  Ask asks[2];
  int cur = 0;
  ask(&asks[cur]);
  std::vector<int> chunk = answer(&asks[cur]);
  while (!chunk.empty()) {
    ++stats->chunks;
    const bool asked = options.prefetch;
    if (asked) ask(&asks[1 - cur]);
    for (int unit : chunk) {
      FrameRecord rec = exec.Compute(unit);
      sends.Send(EncodeUnitRecords({{unit, std::move(rec)}}), 0, kTagRecords, comm);
    }
    if (!asked) ask(&asks[1 - cur]);
    cur = 1 - cur;
    chunk = answer(&asks[cur]);
  }
  sends.Send(std::string(), 0, kTagDone, comm);
  const auto t0 = std::chrono::steady_clock::now();
  sends.WaitAll();
  stats->wait_seconds += SecondsSince(t0);
}

int RanksOnThisNode(MPI_Comm comm, int rank) {
  MPI_Comm node;
  MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
  int n = 1;
  MPI_Comm_size(node, &n);
  MPI_Comm_free(&node);
  return n;
}

std::string EncodeCounts(const RunSummary& s) {
  std::vector<int> v;
  for (const TaskSummary& t : s.tasks) v.insert(v.end(), {t.computed, t.reused, t.flagged, t.failed, t.missing});
  return EncodeInts(v);
}

RunSummary RunProtected(const std::vector<TaskFrames>& tasks, const RunOptions& options, std::string* finish_error) {
  const auto t0 = std::chrono::steady_clock::now();
  MPI_Comm comm = MPI_COMM_WORLD;
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);

  RunSummary summary;
  summary.used_mpi = true;
  summary.ranks = size;
  summary.coordinator = rank == 0;
  RankStats stats;
  stats.rank = rank;
  stats.host = HostName();
  stats.threads = options.threads_per_rank > 0 ? options.threads_per_rank : ThreadsPerRank(RanksOnThisNode(comm, rank));
  ThreadLimit limit(stats.threads);
  UnitExecutor exec(tasks, options, &stats);
  const int n = int(exec.units().size());

  // 1. Earlier results, checked in a strided share per rank, gathered on rank 0.
  std::vector<UnitRecord> valid;
  for (int i = rank; i < n; i += size) {
    FrameRecord rec;
    if (exec.CheckEarlier(i, &rec)) valid.push_back({i, std::move(rec)});
  }
  auto wait0 = std::chrono::steady_clock::now();
  const std::vector<std::string> gathered = GatherBytes(EncodeUnitRecords(valid), rank, size, comm);
  stats.wait_seconds += SecondsSince(wait0);
  valid.clear();

  // 2. The frames to compute, handed out in chunks by rank 0.
  const bool threaded = g_thread_level >= MPI_THREAD_SERIALIZED;
  const bool zero_works = size == 1 || (options.coordinator_works && threaded);
  const int workers = size - 1 + (zero_works ? 1 : 0);
  ProgressReporter progress(options, n, size);
  if (rank == 0) {
    std::vector<FrameRecord> records(static_cast<std::size_t>(n));
    std::vector<char> done(std::size_t(n), 0);
    for (const std::string& bytes : gathered)
      for (auto& [unit, rec] : DecodeUnitRecords(bytes)) {
        done[std::size_t(unit)] = 1;
        records[std::size_t(unit)] = std::move(rec);
      }
    std::vector<int> todo;
    for (int i = 0; i < n; ++i)
      if (!done[std::size_t(i)]) todo.push_back(i);
    progress.Start(n - int(todo.size()));
    CoordinatorState state(std::move(todo), std::move(records), workers, options, &progress);
    if (zero_works) {
      std::thread coordinator;
      if (size > 1) {
        coordinator = std::thread([&] {
          try {
            Coordinate(state, size - 1, comm);
          } catch (const std::exception& e) {
            std::cerr << "hullcap: rank 0 (coordinator): " << e.what() << "; stopping the job\n";
            MPI_Abort(comm, 2);
          }
        });
      }
      for (std::vector<int> chunk = state.NextChunk(&stats); !chunk.empty(); chunk = state.NextChunk(&stats))
        for (int unit : chunk) state.Store(unit, exec.Compute(unit));
      wait0 = std::chrono::steady_clock::now();
      if (coordinator.joinable()) coordinator.join();
      stats.wait_seconds += SecondsSince(wait0);
    } else {
      wait0 = std::chrono::steady_clock::now();
      Coordinate(state, size - 1, comm);
      stats.wait_seconds += SecondsSince(wait0);
    }
    // Units neither valid before nor computed stay kMissing (cannot happen in a finished run).
    stats.wall_seconds = SecondsSince(t0);
    const std::vector<std::string> all_stats = GatherBytes(EncodeRankStats(stats), rank, size, comm);
    for (const std::string& bytes : all_stats) summary.rank_stats.push_back(DecodeRankStats(bytes));
    *finish_error = FinishTasks(tasks, exec.units(), std::move(state.records), &summary);
  } else {
    Work(exec, options, &stats, comm);
    stats.wall_seconds = SecondsSince(t0);
    GatherBytes(EncodeRankStats(stats), rank, size, comm);
    summary.rank_stats = {stats};
  }

  // 3. Every rank learns the outcome, so all return the same status.
  *finish_error = BroadcastBytes(*finish_error, rank, comm);
  const std::vector<int> counts = DecodeInts(BroadcastBytes(rank == 0 ? EncodeCounts(summary) : std::string(), rank, comm));
  if (rank != 0) {
    summary.tasks.resize(tasks.size());
    for (std::size_t t = 0; t < tasks.size() && 5 * t + 4 < counts.size(); ++t) {
      TaskSummary& ts = summary.tasks[t];
      ts.stage = tasks[t].task.stage;
      ts.computed = counts[5 * t];
      ts.reused = counts[5 * t + 1];
      ts.flagged = counts[5 * t + 2];
      ts.failed = counts[5 * t + 3];
      ts.missing = counts[5 * t + 4];
    }
  }
  summary.wall_seconds = SecondsSince(t0);
  return summary;
}
}  // namespace

namespace {
// Appends a length-prefixed string (64-bit length: a camera's statistics are megabytes).
void PutBytes(std::string* out, const std::string& bytes) {
  const std::uint64_t n = bytes.size();
  out->append(reinterpret_cast<const char*>(&n), sizeof n);
  out->append(bytes);
}
std::string GetBytes(const std::string& in, std::size_t* pos) {
  std::uint64_t n = 0;
  if (in.size() - *pos < sizeof n) throw std::runtime_error("shared work: bytes cut short");
  std::memcpy(&n, in.data() + *pos, sizeof n);
  *pos += sizeof n;
  if (in.size() - *pos < n) throw std::runtime_error("shared work: bytes cut short");
  std::string s = in.substr(*pos, std::size_t(n));
  *pos += std::size_t(n);
  return s;
}

// Rank `root`'s bytes to every rank, in pieces (MPI counts are ints), each broadcast polled with sleeps.
std::string BroadcastLarge(const std::string& mine, int root, int rank, MPI_Comm comm) {
  std::uint64_t n = rank == root ? mine.size() : 0;
  MPI_Request req;
  MPI_Ibcast(&n, 1, MPI_UINT64_T, root, comm, &req);
  WaitPolitely(&req);
  std::string out = rank == root ? mine : std::string(std::size_t(n), '\0');
  constexpr std::uint64_t kPiece = std::uint64_t(1) << 26;  // 64 MiB
  for (std::uint64_t at = 0; at < n; at += kPiece) {
    const int len = int(std::min(kPiece, n - at));
    MPI_Ibcast(out.data() + at, len, MPI_BYTE, root, comm, &req);
    WaitPolitely(&req);
  }
  return out;
}
}  // namespace

std::vector<std::string> BuildOnceAndShareWithMpi(int count, const ItemBuilder& build, const RunOptions& options) {
  EnsureMpi();
  MPI_Comm comm = MPI_COMM_WORLD;
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  std::vector<int> mine;
  for (int i = rank; i < count; i += size) mine.push_back(i);
  // This rank's share: status byte ('1' built, '0' failed), then per item its bytes, or the sentence.
  std::string encoded;
  if (!mine.empty()) {
    try {
      const int threads =
          options.threads_per_rank > 0 ? options.threads_per_rank : ThreadsPerRank(RanksOnThisNode(comm, rank));
      ThreadLimit limit(threads);
      const std::vector<std::string> built = build(mine);
      if (built.size() != mine.size())
        throw InputError("shared work: " + std::to_string(built.size()) + " results for " +
                         std::to_string(mine.size()) + " items");
      encoded = "1";
      for (const std::string& b : built) PutBytes(&encoded, b);
    } catch (const std::exception& e) {
      encoded = "0";
      PutBytes(&encoded, e.what());
    }
  }
  std::vector<std::string> items(static_cast<std::size_t>(count));
  std::string first_error;
  int first_error_item = count;
  for (int root = 0; root < size && root < count; ++root) {
    const std::string bytes = BroadcastLarge(encoded, root, rank, comm);
    std::size_t pos = 1;
    if (bytes.empty()) throw std::runtime_error("shared work: rank " + std::to_string(root) + " sent nothing");
    if (bytes[0] == '0') {
      if (root < first_error_item) first_error_item = root, first_error = GetBytes(bytes, &pos);
      continue;
    }
    for (int i = root; i < count; i += size) items[std::size_t(i)] = GetBytes(bytes, &pos);
  }
  if (!first_error.empty()) throw InputError(first_error);
  return items;
}

RunSummary RunFrameTasksWithMpi(const std::vector<TaskFrames>& tasks, const RunOptions& options) {
  EnsureMpi();
  std::string finish_error;
  RunSummary summary;
  try {
    summary = RunProtected(tasks, options, &finish_error);
  } catch (const std::exception& e) {
    // The other ranks would wait for this one forever: stop the whole job instead.
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    std::cerr << "hullcap: rank " << rank << " on " << HostName() << ": " << e.what() << "; stopping the job\n";
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  if (!finish_error.empty()) throw InputError(finish_error);
  return summary;
}

}  // namespace hullcap::distributed
