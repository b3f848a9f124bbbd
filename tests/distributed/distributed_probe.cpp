// distributed_probe: the probe stage (probe_task.h) as a program, for the MPI tests and the
// distributed benchmark. Launch `run` under mpirun to spread the frames over ranks.
//   distributed_probe make-session DIR [--frames N] [--cameras C] [--first F] [--width W --height H]
//   distributed_probe run DIR... [--rounds R] [--sleep-ms MS] [--chunk N] [--stats FILE] [--pid-dir DIR] ...
#include "common/input_error.h"
#include "studio_app/distributed/frame_runner.h"
#include "tests/distributed/probe_task.h"

#include "common/atomic_file.h"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <iostream>

using namespace hullcap;
using namespace hullcap::distributed;

int main(int argc, char** argv) {
  CLI::App app{"distributed_probe - a synthetic per-frame stage for the frame runner"};
  app.require_subcommand(1);

  auto* make = app.add_subcommand("make-session", "Write a synthetic session");
  std::string make_dir;
  testing::ProbeSessionOptions so;
  make->add_option("dir", make_dir)->required();
  make->add_option("--frames", so.frames);
  make->add_option("--cameras", so.cameras);
  make->add_option("--first", so.first_frame);
  make->add_option("--width", so.width);
  make->add_option("--height", so.height);

  auto* run = app.add_subcommand("run", "Run the probe stage over sessions");
  std::vector<std::string> dirs;
  testing::ProbeOptions po;
  RunOptions ro;
  ro.progress_seconds = 0;
  std::string mpi = "auto", stats_file, pid_dir;
  std::vector<int> flag, fail;
  bool no_zero_work = false, no_prefetch = false;
  run->add_option("dirs", dirs)->required();
  run->add_option("--rounds", po.work_rounds);
  run->add_option("--sleep-ms", po.sleep_ms);
  run->add_option("--flag", flag);
  run->add_option("--fail", fail);
  run->add_option("--chunk", ro.chunk_frames);
  run->add_option("--max-chunk", ro.max_chunk_frames);
  run->add_option("--threads", ro.threads_per_rank);
  run->add_option("--mpi", mpi);
  run->add_option("--stats", stats_file, "Write the run's figures (JSON) here (coordinator)");
  run->add_option("--pid-dir", pid_dir, "Write <dir>/rank<r>.pid before the run");
  run->add_flag("--no-coordinator-work", no_zero_work);
  run->add_flag("--no-prefetch", no_prefetch);
  run->add_flag("--recompute", ro.recompute);

  int code = 0;
  try {
    app.parse(argc, argv);
    if (make->parsed()) {
      testing::WriteProbeSession(make_dir, so);
      return 0;
    }
    ro.mpi = ParseMpiMode(mpi);
    ro.coordinator_works = !no_zero_work;
    ro.prefetch = !no_prefetch;
    po.flag_frames.insert(flag.begin(), flag.end());
    po.fail_frames.insert(fail.begin(), fail.end());
    if (!pid_dir.empty())
      WriteFileAtomically(pid_dir + "/rank" + std::to_string(DetectLaunch().rank) + ".pid",
                          std::to_string(::getpid()) + "\n");
    std::vector<TaskFrames> tasks;
    for (const std::string& d : dirs) {
      auto session = std::make_shared<const Session>(Session::Open(d));
      std::vector<int> frames;
      for (int f = session->first_frame(); f < session->end_frame(); ++f) frames.push_back(f);
      tasks.push_back({testing::MakeProbeTask(session, po), frames});
    }
    const RunSummary s = RunFrameTasks(tasks, ro);
    if (s.coordinator) {
      std::cout << s.Summary();
      if (!stats_file.empty()) WriteFileAtomically(stats_file, s.StatsJson());
    }
    code = s.complete() ? 0 : 3;
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "distributed_probe: " << e.what() << "\n";
    return 2;
  }
  return code;
}
