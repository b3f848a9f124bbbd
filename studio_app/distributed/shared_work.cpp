#include "studio_app/distributed/shared_work.h"

#include "common/input_error.h"

#ifdef HULLCAP_HAVE_MPI
#include "studio_app/distributed/mpi_frame_runner.h"
#endif

namespace hullcap::distributed {

bool UsesMpi(const RunOptions& options) {
  if (!BuiltWithMpi()) return false;
  return options.mpi == MpiMode::kOn || (options.mpi == MpiMode::kAuto && DetectLaunch().under_mpi);
}

std::vector<std::string> BuildOnceAndShare(int count, const ItemBuilder& build, const RunOptions& options) {
  if (count < 0) throw InputError("shared work: the item count must be >= 0");
#ifdef HULLCAP_HAVE_MPI
  if (UsesMpi(options)) return BuildOnceAndShareWithMpi(count, build, options);
#endif
  std::vector<int> all;
  for (int i = 0; i < count; ++i) all.push_back(i);
  std::vector<std::string> out = build(all);
  if (out.size() != all.size())
    throw InputError("shared work: " + std::to_string(out.size()) + " results for " + std::to_string(count) + " items");
  return out;
}

}  // namespace hullcap::distributed
