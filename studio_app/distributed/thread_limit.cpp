#include "studio_app/distributed/thread_limit.h"

#include <sched.h>

#include <opencv2/core/utility.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <thread>

namespace hullcap::distributed {

struct ThreadLimit::Impl {
  explicit Impl(int n) : control(tbb::global_control::max_allowed_parallelism, std::size_t(n)), cv_before(cv::getNumThreads()) {
    cv::setNumThreads(n);
  }
  ~Impl() { cv::setNumThreads(cv_before); }
  tbb::global_control control;
  int cv_before;
};

ThreadLimit::ThreadLimit(int threads) : threads_(threads > 0 ? threads : 0) {
  if (threads_ > 0) impl_ = std::make_unique<Impl>(threads_);
}

ThreadLimit::~ThreadLimit() = default;

int ThreadsPerRank(int ranks_on_node) {
  const int cores = std::max(1, int(std::thread::hardware_concurrency()));
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    // mpirun binds ranks to cores unless oversubscribed: a bound rank uses exactly its cores.
    const int mine = CPU_COUNT(&set);
    if (mine > 0 && mine < cores) return mine;
  }
  return std::max(1, cores / std::max(1, ranks_on_node));
}

}  // namespace hullcap::distributed
