// hullcap stream <session>: plays a tracked session's poses (tracking/) as a skeleton stream
// ("hullcap-skeleton-stream/1", docs/streaming.md) to a UDP address at the session's frame rate:
// a take replayed into Blender (python/blender/hullcap_live_link.py) or any other client, and the
// stream tested end to end without cameras.
#include "studio_app/commands.h"

#include "common/input_error.h"
#include "session/session.h"
#include "studio_app/app_tracked_session.h"
#include "studio_app/stream/osc_skeleton_sender.h"
#include "studio_app/stream/skeleton_stream_rig.h"
#include "studio_app/stream/skeleton_stream_sender.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

namespace hullcap::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void StopStreaming(int) { g_stop = true; }

struct StreamArgs {
  std::string session;
  std::string template_path;
  std::string tracking_dir;
  std::string target = "127.0.0.1:" + std::to_string(stream::kDefaultStreamPort);
  std::string osc_target;  // HOST:PORT: the same poses as OSC bundles too
  double fps = -1;  // < 0: the session's
  bool loop = false;
  bool quiet = false;
  stream::StreamRigOptions rig;
};

void Stream(const StreamArgs& a) {
  if (!std::filesystem::is_directory(a.session))
    throw InputError("stream: the session folder " + a.session + " does not exist.");
  stream::SenderOptions so;
  stream::ParseStreamTarget(a.target, &so);
  if (const std::string e = a.rig.Check(); !e.empty()) throw InputError("stream: " + e);
  const Session session = Session::Open(a.session);
  const double fps = a.fps < 0 ? session.info().fps : a.fps;
  if (!(fps >= 0)) throw InputError("stream: --fps must be zero (as fast as possible) or a positive frame rate.");
  const TrackedSession t = LoadTrackedSession(session, a.tracking_dir, a.template_path, "stream");
  const stream::SkeletonStreamRig rig(t.body.model, session.info().fps, a.rig);
  stream::SkeletonStreamSender sender(so, rig.description());
  std::unique_ptr<stream::OscSkeletonSender> osc;
  if (!a.osc_target.empty()) {
    stream::SenderOptions oo;
    stream::ParseStreamTarget(a.osc_target, &oo, "--osc-to");
    osc = std::make_unique<stream::OscSkeletonSender>(oo, rig.description());
  }

  std::map<int, const TrackedFrame*> by_frame;
  for (const TrackedFrame& f : t.frames) by_frame[f.frame] = &f;
  const int first = session.first_frame(), count = session.info().frame_count;
  const double session_fps = session.info().fps > 0 ? session.info().fps : 30.0;
  if (!a.quiet)
    std::cout << "streaming " << count << " frames of " << a.session << " (" << rig.description().joints.size()
              << " joints, " << stream::EncodeSkeletonDescription(rig.description(), 0).size() << "-byte description, "
              << stream::SkeletonFrameBytes(rig.description().joints.size()) << "-byte frames) to "
              << sender.target() << (a.loop ? ", looping (Ctrl-C stops)" : "") << std::endl;

  g_stop = false;
  auto old_int = std::signal(SIGINT, StopStreaming);
  auto old_term = std::signal(SIGTERM, StopStreaming);
  const auto start = std::chrono::steady_clock::now();
  long sent = 0, failed = 0;
  for (long pass = 0; !g_stop && (pass == 0 || a.loop); ++pass) {
    for (int i = 0; i < count && !g_stop; ++i) {
      const long n = pass * count + i;  // frames played so far: the clock of the replay
      if (fps > 0) std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                              std::chrono::duration<double>(n / fps)));
      const int frame = first + i;
      const auto timestamp_ns = std::int64_t(double(n) / session_fps * 1e9);
      auto it = by_frame.find(frame);
      const stream::SkeletonFrame f = it == by_frame.end()
                                          ? rig.Pose(frame, timestamp_ns, stream::FrameStatus::kFailed, {})
                                          : rig.Frame(frame, timestamp_ns, it->second->fit);
      failed += f.status == stream::FrameStatus::kFailed;
      sender.Send(f);
      if (osc) osc->Send(f);
      ++sent;
    }
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const stream::SenderStats& s = sender.stats();
  char b[512];
  std::snprintf(b, sizeof b,
                "streamed %ld frames (%ld failed) to %s in %.2f s (%.1f frames/s): %llu frame and %llu description "
                "datagrams, %llu bytes, %llu dropped (socket buffer full), %llu refused",
                sent, failed, sender.target().c_str(), seconds, seconds > 0 ? sent / seconds : 0.0,
                (unsigned long long)s.frames, (unsigned long long)s.descriptions, (unsigned long long)s.bytes,
                (unsigned long long)s.dropped, (unsigned long long)s.failed);
  std::cout << b << (s.last_error.empty() ? "" : "; last: " + s.last_error) << std::endl;
  if (osc) {
    const stream::OscSenderStats& o = osc->stats();
    std::snprintf(b, sizeof b, "OSC: %llu frames in %llu bundles, %llu bytes to %s, %llu frames refused",
                  (unsigned long long)o.frames, (unsigned long long)o.datagrams, (unsigned long long)o.bytes,
                  osc->target().c_str(), (unsigned long long)o.failed);
    std::cout << b << (o.last_error.empty() ? "" : "; last: " + o.last_error) << std::endl;
  }
}

void AddStreamCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "stream", "Play a tracked session's poses as a live skeleton stream over UDP (docs/streaming.md)");
  auto a = std::make_shared<StreamArgs>();
  cmd->add_option("session", a->session, "Tracked session folder (with tracking/ from 'hullcap track')")->required();
  cmd->add_option("--template", a->template_path, "Body template (default: the one 'hullcap track' used)");
  cmd->add_option("--tracking", a->tracking_dir, "Folder of the pose files (default <session>/tracking)");
  cmd->add_option("--stream-to", a->target, "HOST:PORT the client listens on")->capture_default_str();
  cmd->add_option("--osc-to", a->osc_target,
                  "Also send the poses as OSC bundles to HOST:PORT (e.g. 127.0.0.1:9000; docs/streaming.md, \"OSC\")");
  cmd->add_option("--fps", a->fps, "Frames per second to play at (default: the session's; 0 = as fast as possible)");
  cmd->add_flag("--loop", a->loop, "Play the take over and over until stopped (Ctrl-C)");
  cmd->add_option("--rest", a->rig.rest, "Rest pose of the streamed armature: tpose, apose or scan")->capture_default_str();
  cmd->add_option("--names", a->rig.names, "Joint names: hullcap, mixamo, humanik or unreal")->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "Only the summary");
  cmd->callback([a] { Stream(*a); });
}

}  // namespace

HULLCAP_COMMAND(stream, AddStreamCommand);

}  // namespace hullcap::app
