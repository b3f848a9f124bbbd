// The digest stage on the command line (`hullcap batch --stages digest`): it has no options.
#include "studio_app/stage_registry.h"

#include "studio_app/distributed/session_digest_stage.h"

namespace hullcap::app {
namespace {

class DigestStageCommand final : public StageCommand {
 public:
  void AddOptions(StageOptions&) override {}
  std::shared_ptr<FrameStage> Make(std::shared_ptr<const Session> session, const distributed::RunOptions&,
                                   const StageWarning&) override {
    return std::make_shared<distributed::SessionDigestStage>(std::move(session));
  }
};

}  // namespace

HULLCAP_STAGE(digest, "every camera image read, checked and hashed (<session>/digest)", DigestStageCommand);

}  // namespace hullcap::app
