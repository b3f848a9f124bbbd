// The "digest" stage: per frame, every camera's image is read and checked (missing, unreadable,
// truncated, wrong size) and its decoded pixels are hashed. The summary <session>/digest/digest.json
// lists every frame in order. It verifies a session after it was copied to a cluster's shared
// storage (the same session gives the same digest, whatever the PNG encoder), and it is the
// simplest real stage for the frame runner: `hullcap batch --stages digest SESSION...`.
#pragma once

#include "session/session.h"
#include "session/frame_stage.h"
#include "studio_app/distributed/frame_task.h"

#include <memory>
#include <string>
#include <vector>

namespace hullcap::distributed {

struct DigestOptions {
  std::string out_dir;         // empty = <session>/digest
  std::string Check() const;   // empty when valid
};

class SessionDigestStage final : public FrameStage {
 public:
  SessionDigestStage(std::shared_ptr<const Session> session, const DigestOptions& options = {});
  std::string name() const override { return "digest"; }
  const std::vector<int>& frames() const override { return frames_; }
  std::string base_dir() const override;
  std::string records_dir() const override;
  std::vector<std::string> output_dirs() const override { return {out_dir_}; }
  FrameInputs Inputs(int frame) const override;
  FrameOutcome Run(int frame) const override;
  void Finish(const std::vector<FrameRecord>& records) override;

 private:
  std::shared_ptr<const Session> session_;
  std::string out_dir_;
  std::vector<int> frames_;
};

// Per frame: <out_dir>/<frame, 6 digits>.json, the frame record in <out_dir>/frame_records/, and at
// the end <out_dir>/digest.json and digest_options.json (coordinator). A frame with a bad image is
// flagged and names the camera.
FrameTask MakeDigestTask(std::shared_ptr<const Session> session, const DigestOptions& options = {});

// The session's frames, first to last.
std::vector<int> SessionFrames(const Session& session);

}  // namespace hullcap::distributed
