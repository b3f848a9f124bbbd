#include "capture/camera_array.h"

#include "capture/internal/aravis_glue.h"
#include "capture/internal/sanitizer_handoff.h"
#include "capture/trigger_clock.h"
#include "common/input_error.h"
#include "rigs/rig.h"

#include <tbb/parallel_for.h>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace hullcap::capture {

std::vector<CameraSpec> CameraSpecsFromRig(const Rig& rig) {
  std::vector<CameraSpec> v;
  for (const Camera& c : rig.cameras) v.push_back({c.name, c.serial, "", c.width, c.height});
  return v;
}

bool FramesetView::Complete() const {
  return std::all_of(frames.begin(), frames.end(), [](const FrameView& f) { return f.state == SlotState::kFilled; });
}

std::vector<int> FramesetView::MissingCameras() const {
  std::vector<int> out;
  for (int c = 0; c < int(frames.size()); ++c)
    if (frames[c].state != SlotState::kFilled) out.push_back(c);
  return out;
}

std::string FeatureReport::Describe() const {
  std::string s = "camera " + camera + ": " + feature + " = " + (ok ? applied : requested);
  if (!ok) s += " FAILED";
  if (!note.empty()) s += " (" + note + ")";
  return s;
}

std::string SimulatedStudioOptions::Check() const {
  if (!provider) return "simulation.provider must be set (the frames the simulated cameras show)";
  if (prepared_frames < 0) return "simulation.prepared_frames must not be negative";
  return "";
}

std::string CameraArrayOptions::Check() const {
  if (cameras.empty()) return "no cameras given";
  std::set<std::string> names;
  for (const CameraSpec& c : cameras) {
    if (c.name.empty()) return "a camera has no name";
    if (!names.insert(c.name).second) return "camera name " + c.name + " is used twice";
    if (c.width <= 0 || c.height <= 0) return "camera " + c.name + " has no image size";
    if (!simulated && c.serial.empty() && c.device_id.empty())
      return "camera " + c.name + " has neither a serial nor a device address";
  }
  if (!(camera_lost_timeout_s > 0)) return "camera_lost_timeout_s must be positive";
  const std::string p = profile.Check();
  if (!p.empty()) return "profile: " + p;
  if (simulated) {
    const std::string s = simulation.Check();
    if (!s.empty()) return s;
  }
  return "";
}

namespace {
using Clock = std::chrono::steady_clock;
std::uint64_t SteadyNs() {
  return std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
}
// Aravis's system timestamps are g_get_real_time() in nanoseconds; trigger times must use the same clock.
std::uint64_t HostRealtimeNs() { return std::uint64_t(g_get_real_time()) * 1000ull; }

struct FrameMeta {
  std::uint64_t camera_ts = 0;
  std::uint64_t system_ts = 0;
  std::uint64_t frame_id = 0;
};
}  // namespace

struct CameraArray::Impl {
  struct Cam {
    Impl* impl = nullptr;
    int index = 0;
    CameraSpec spec;
    ArvDevice* fake_device = nullptr;
    ArvCamera* camera = nullptr;
    ArvStream* stream = nullptr;
    std::string vendor, model, address;
    std::size_t frame_bytes = 0;
    std::size_t buffer_bytes = 0;
    std::size_t stride = 0;
    std::uint8_t* pool = nullptr;
    std::vector<ArvBuffer*> buffers;
    std::vector<FrameMeta> meta;
    // Simulation.
    std::vector<std::vector<std::uint8_t>> prepared;
    cv::Mat scratch;
    // Statistics (stats_mutex).
    FpsMeter fps;
    std::uint64_t completed = 0, failed = 0, trigger_errors = 0;
    std::string last_failure;
    std::uint64_t base_underruns = 0;
    std::uint64_t final_underruns = 0, final_missing = 0, final_resent = 0, final_resend_requests = 0;
    bool final_valid = false;
    // Loss detection (collector thread, except where atomic).
    std::uint64_t last_arrival_ns = 0;           // steady clock; streaming start before its first frame
    std::atomic<bool> lost{false};               // read by the trigger thread
    std::atomic<bool> control_lost{false};       // set by Aravis's heartbeat thread
    std::atomic<bool> trigger_failed{false};     // a trigger went unanswered since its last frame
    gulong control_lost_handler = 0;
    // A lost camera's stream and device are released on a thread of their own while the others
    // record on: Aravis waits out the acknowledge timeouts of a device that does not answer (about
    // 7 s), which would otherwise hold up stopping. `stream` is guarded by stream_mutex from then on.
    std::mutex stream_mutex;
    std::thread reaper;
    // Software trigger: one thread per camera, so a camera that stops answering (every command
    // then waits for Aravis's acknowledge timeout and retries) never delays the others.
    std::thread trigger_thread;
    std::mutex trigger_mutex;
    std::condition_variable trigger_cv;
    bool trigger_pending = false, trigger_busy = false, trigger_stop = false;
  };

  CameraArrayOptions opt;
  std::vector<std::unique_ptr<Cam>> cams;
  std::vector<FeatureReport> reports;
  PixelFormat format = PixelFormat::kMono8;
  double frame_rate = 30;
  bool by_trigger = false;
  TriggerClock clock;

  std::unique_ptr<FramesetAssembler> assembler;
  FramesetSink sink;
  std::thread collector, delivery, trigger;
  std::atomic<bool> running{false};
  std::atomic<bool> stop_collect{false};
  std::atomic<bool> stop_trigger{false};

  std::mutex wake_mutex;
  std::condition_variable wake_cv;
  std::atomic<int> pending{0};

  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::deque<AssembledFrameset> queue;
  bool queue_done = false;

  std::mutex step_mutex;
  std::condition_variable step_cv;
  std::int64_t last_closed = -1;

  // Start-up: framesets before every camera delivered are partial by construction, not losses.
  std::vector<bool> seen;
  std::vector<std::uint64_t> missing_counted;  // per camera, framesets it is missing from (after start-up)
  std::vector<std::int64_t> first_seq;
  bool warm = false;
  std::int64_t start_seq = 0;

  mutable std::mutex stats_mutex;
  std::vector<CameraLoss> losses;
  std::mutex loss_mutex;  // a loss is not declared once stopping began
  bool stopping = false;
  FramesetCounts counts;
  bool has_last_seq = false;
  std::int64_t last_seq = 0;
  std::vector<AssemblerCameraCounts> assembler_counts;
  std::string sink_error;
  Clock::time_point started;
  double streamed_s = 0;

  ~Impl();
  void OpenReal();
  void OpenSimulated();
  void Prepare();
  void Configure();
  void Start(FramesetSink s);
  void Stop();
  void CollectorLoop();
  void DeliveryLoop();
  void TriggerLoop();
  void CameraTriggerLoop(Cam& cam);
  void CheckForLostCameras(std::vector<AssembledFrameset>* closed);
  void ReleaseLostCamera(Cam& cam);
  void SnapshotCamera(Cam& cam, bool final);
  static void OnControlLost(ArvDevice* device, gpointer user);
  void HandleBuffer(Cam& cam, ArvBuffer* b, std::vector<AssembledFrameset>* closed, std::vector<RejectedFrame>* rejected);
  void Dispatch(std::vector<AssembledFrameset>* closed);
  void Release(const AssembledFrameset& fs);
  void SnapshotStreamStats(bool final);

  static void StreamCallback(void* user, ArvStreamCallbackType type, ArvBuffer* buffer);
  static void Fill(ArvBuffer* buffer, void* user, guint32 exposure_us, guint32 gain, ArvPixelFormat pf);
  static void FillImage(ArvBuffer* buffer, Cam* cam);
  static std::uint64_t ExposureTimestamp(Cam* cam, ArvBuffer* buffer);
};

CameraArray::Impl::~Impl() {
  Stop();
  for (auto& c : cams) {
    if (c->reaper.joinable()) c->reaper.join();
    if (c->trigger_thread.joinable()) c->trigger_thread.join();
    if (c->camera && c->control_lost_handler) g_signal_handler_disconnect(arv_camera_get_device(c->camera), c->control_lost_handler);
    if (c->camera) g_object_unref(c->camera);
    if (c->fake_device) g_object_unref(c->fake_device);
    std::free(c->pool);
  }
}

void CameraArray::Impl::OnControlLost(ArvDevice*, gpointer user) {
  Cam* cam = static_cast<Cam*>(user);
  cam->control_lost = true;
  cam->impl->wake_cv.notify_one();
}

void CameraArray::Impl::StreamCallback(void* user, ArvStreamCallbackType type, ArvBuffer*) {
  if (type != ARV_STREAM_CALLBACK_TYPE_BUFFER_DONE) return;
  Impl* impl = static_cast<Cam*>(user)->impl;
  impl->pending.fetch_add(1, std::memory_order_relaxed);
  impl->wake_cv.notify_one();
}

// A fake camera stamps a frame when its thread wakes to fill it, a real camera at exposure. The
// thread sleeps until the next multiple of its frame period (of real time, in whole microseconds),
// so that multiple is the frame's exposure: the timestamp is set back to it. A thread that the host
// woke late then still gives its frame the instant it was due, as a real camera's clock would (its
// delivery is late, its instant is not), instead of showing the next frame's image in the next
// frameset. Free run only; a triggered fake camera's frame is the trigger's.
std::uint64_t CameraArray::Impl::ExposureTimestamp(Cam* cam, ArvBuffer* buffer) {
  const std::uint64_t ts = arv_buffer_get_timestamp(buffer);
  ArvFakeCamera* fake = arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(cam->fake_device));
  guint32 trigger_mode = 0, period_us = 0;
  if (!fake || !arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_MODE, &trigger_mode) ||
      trigger_mode != 0 ||
      !arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_ACQUISITION_FRAME_PERIOD_US, &period_us) ||
      period_us == 0)
    return ts;
  const std::uint64_t exposure = FramePeriodStart(ts, period_us);
  arv_buffer_set_timestamp(buffer, exposure);
  return exposure;
}

void CameraArray::Impl::Fill(ArvBuffer* buffer, void* user, guint32, guint32, ArvPixelFormat) {
  if (!buffer) return;
  // The buffer came out of Aravis's input queue and goes into its output queue after this: the
  // hand-off is marked on this side too, so ThreadSanitizer orders the image written here between
  // the reads of its previous frame and those of this one (the queues' locking it cannot see).
  internal::HandOffAcquire(buffer);
  FillImage(buffer, static_cast<Cam*>(user));
  internal::HandOffRelease(buffer);
}

void CameraArray::Impl::FillImage(ArvBuffer* buffer, Cam* cam) {
  // Runs in the fake camera's stream thread. arv_buffer_get_image_data reports size 0 in-process,
  // so the buffer is found through its user data and the size comes from the configuration.
  const auto slot = reinterpret_cast<std::uintptr_t>(arv_buffer_get_user_data(buffer));
  if (slot == 0 || slot > cam->buffers.size()) return;
  std::uint8_t* dst = cam->pool + (slot - 1) * cam->stride;
  Impl* impl = cam->impl;
  const std::uint64_t ts = ExposureTimestamp(cam, buffer);
  impl->clock.SetEpochOnce(ts);
  const std::int64_t seq = std::max<std::int64_t>(0, impl->clock.SeqFor(ts));
  if (!cam->prepared.empty()) {
    const auto& src = cam->prepared[std::size_t(seq) % cam->prepared.size()];
    std::memcpy(dst, src.data(), cam->frame_bytes);
    return;
  }
  impl->opt.simulation.provider(cam->index, std::uint64_t(seq), cam->scratch);
  const cv::Mat& m = cam->scratch;
  if (m.type() == CV_8UC3 && m.cols == cam->spec.width && m.rows == cam->spec.height) {
    BgrToRaw(m, impl->format, dst);
  } else if (m.type() == CV_8UC1 && m.cols == cam->spec.width && m.rows == cam->spec.height &&
             BytesPerPixel(impl->format) == 1) {
    for (int y = 0; y < m.rows; ++y) std::memcpy(dst + std::size_t(y) * std::size_t(m.cols), m.ptr(y), std::size_t(m.cols));
  } else {
    std::memset(dst, 0, cam->frame_bytes);  // a provider bug: show black, never overrun the buffer
  }
}

void CameraArray::Impl::OpenSimulated() {
  for (std::size_t i = 0; i < opt.cameras.size(); ++i) {
    auto cam = std::make_unique<Cam>();
    cam->impl = this;
    cam->index = int(i);
    cam->spec = opt.cameras[i];
    const std::string serial = cam->spec.serial.empty() ? cam->spec.name : cam->spec.serial;
    GError* err = nullptr;
    cam->fake_device = arv_fake_device_new(serial.c_str(), &err);
    if (!cam->fake_device)
      throw InputError("cannot create the simulated camera " + cam->spec.name + ": " + aravis::TakeError(&err));
    cam->camera = arv_camera_new_with_device(cam->fake_device, &err);
    if (!cam->camera)
      throw InputError("cannot open the simulated camera " + cam->spec.name + ": " + aravis::TakeError(&err));
    arv_fake_camera_set_fill_pattern(arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(cam->fake_device)), &Impl::Fill,
                                     cam.get());
    cam->vendor = "Aravis";
    cam->model = "Fake (simulated studio)";
    cam->address = "in-process";
    cams.push_back(std::move(cam));
  }
}

void CameraArray::Impl::OpenReal() {
  // Discover until every camera answered or the timeout passed (cameras boot at different speeds).
  std::map<std::string, std::pair<std::string, std::string>> by_serial;  // serial -> (device id, address)
  const auto deadline = Clock::now() + std::chrono::milliseconds(int(opt.discovery_timeout_s * 1000));
  for (;;) {
    arv_update_device_list();
    for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
      const char* s = arv_get_device_serial_nbr(i);
      const char* id = arv_get_device_id(i);
      const char* a = arv_get_device_address(i);
      if (s && id) by_serial[s] = {id, a ? a : ""};
    }
    bool all = true;
    for (const CameraSpec& c : opt.cameras)
      if (c.device_id.empty() && !by_serial.count(c.serial)) all = false;
    if (all || Clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  std::vector<std::string> missing;
  for (const CameraSpec& c : opt.cameras)
    if (c.device_id.empty() && !by_serial.count(c.serial)) missing.push_back(c.name + " (serial " + c.serial + ")");
  if (!missing.empty()) {
    std::string s = std::to_string(missing.size()) + (missing.size() == 1 ? " camera was" : " cameras were") +
                    " not found on the network: ";
    for (std::size_t i = 0; i < missing.size(); ++i) s += (i ? ", " : "") + missing[i];
    s += " (" + std::to_string(by_serial.size()) + " cameras answered discovery)";
    throw InputError(s);
  }
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < opt.cameras.size(); ++i) {
    auto cam = std::make_unique<Cam>();
    cam->impl = this;
    cam->index = int(i);
    cam->spec = opt.cameras[i];
    std::string id = cam->spec.device_id;
    if (id.empty()) {
      id = by_serial[cam->spec.serial].first;
      cam->address = by_serial[cam->spec.serial].second;
    } else {
      cam->address = id;
    }
    GError* err = nullptr;
    cam->camera = arv_camera_new(id.c_str(), &err);
    if (cam->camera)
      cam->control_lost_handler = g_signal_connect(arv_camera_get_device(cam->camera), "control-lost",
                                                   G_CALLBACK(&Impl::OnControlLost), cam.get());
    if (!cam->camera) {
      problems.push_back("camera " + cam->spec.name + " (serial " + cam->spec.serial + ", " + id +
                         ") cannot be opened: " + aravis::TakeError(&err));
      continue;
    }
    const char* v = arv_camera_get_vendor_name(cam->camera, &err);
    aravis::TakeError(&err);
    const char* m = arv_camera_get_model_name(cam->camera, &err);
    aravis::TakeError(&err);
    const char* s = arv_camera_get_device_serial_number(cam->camera, &err);
    aravis::TakeError(&err);
    cam->vendor = v ? v : "";
    cam->model = m ? m : "";
    if (cam->spec.serial.empty() && s) cam->spec.serial = s;
    if (!cam->spec.serial.empty() && s && cam->spec.serial != s)
      problems.push_back("camera " + cam->spec.name + " at " + id + " has serial " + s + ", but the rig says " +
                         cam->spec.serial);
    cams.push_back(std::move(cam));
  }
  if (!problems.empty()) {
    std::string s = "cameras could not be opened:";
    for (const std::string& p : problems) s += "\n  " + p;
    throw InputError(s);
  }
}

void CameraArray::Impl::Configure() {
  std::vector<std::string> problems;
  for (auto& cam : cams) aravis::ApplyProfile(cam->camera, cam->spec, opt.profile, &reports, &problems);
  if (!problems.empty()) {
    std::string s = std::to_string(problems.size()) +
                    (problems.size() == 1 ? " camera setting of profile '" : " camera settings of profile '") +
                    opt.profile.name + "' could not be applied:";
    for (const std::string& p : problems) s += "\n  " + p;
    throw InputError(s);
  }
  format = opt.profile.pixel_format;
  by_trigger = opt.profile.EffectiveGrouping(opt.simulated) == Grouping::kTrigger;
  frame_rate = opt.profile.frame_rate;
  if (opt.profile.trigger == TriggerMode::kFreeRun) {
    GError* err = nullptr;
    const double r = arv_camera_get_frame_rate(cams.front()->camera, &err);
    if (aravis::TakeError(&err).empty() && r > 0) frame_rate = r;
  }
  for (auto& cam : cams) {
    cam->frame_bytes = FrameBytes(cam->spec.width, cam->spec.height, format);
    GError* err = nullptr;
    const guint payload = arv_camera_get_payload(cam->camera, &err);
    aravis::TakeError(&err);
    cam->buffer_bytes = std::max<std::size_t>(cam->frame_bytes, payload);
    cam->stride = (cam->buffer_bytes + 4095) / 4096 * 4096;
    const std::size_t n = std::size_t(opt.profile.buffers_per_camera);
    cam->pool = static_cast<std::uint8_t*>(std::aligned_alloc(4096, cam->stride * n));
    if (!cam->pool) throw InputError("cannot allocate " + std::to_string(cam->stride * n >> 20) + " MiB of buffers for camera " + cam->spec.name);
    std::memset(cam->pool, 0, cam->stride * n);  // touch the pages now, not on the first frames
    cam->meta.assign(n, FrameMeta{});
  }
}

void CameraArray::Impl::Prepare() {
  const int n = opt.simulation.prepared_frames;
  if (n <= 0) return;
  for (auto& cam : cams) cam->prepared.assign(std::size_t(n), std::vector<std::uint8_t>());
  for (int k = 0; k < n; ++k) {
    tbb::parallel_for(0, int(cams.size()), [&](int c) {
      Cam& cam = *cams[std::size_t(c)];
      cv::Mat m;
      opt.simulation.provider(c, std::uint64_t(k), m);
      std::vector<std::uint8_t>& raw = cam.prepared[std::size_t(k)];
      raw.assign(cam.frame_bytes, 0);
      if (m.type() == CV_8UC3 && m.cols == cam.spec.width && m.rows == cam.spec.height) {
        BgrToRaw(m, format, raw.data());
      } else if (m.type() == CV_8UC1 && m.cols == cam.spec.width && m.rows == cam.spec.height &&
                 BytesPerPixel(format) == 1) {
        for (int y = 0; y < m.rows; ++y)
          std::memcpy(raw.data() + std::size_t(y) * std::size_t(m.cols), m.ptr(y), std::size_t(m.cols));
      } else {
        throw InputError("the simulated studio's frame " + std::to_string(k) + " of camera " + cam.spec.name +
                         " is not a " + std::to_string(cam.spec.width) + "x" + std::to_string(cam.spec.height) +
                         " BGR image");
      }
    });
    if (opt.simulation.progress) opt.simulation.progress(k + 1, n);
  }
}

void CameraArray::Impl::SnapshotStreamStats(bool final) {
  for (auto& cam : cams) SnapshotCamera(*cam, final);
}

void CameraArray::Impl::SnapshotCamera(Cam& c, bool final) {
  Cam* cam = &c;
  std::lock_guard<std::mutex> stream_lock(cam->stream_mutex);
  {
    if (!cam->stream) return;
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(cam->stream, &completed, &failures, &underruns);
    std::uint64_t missing = 0, resent = 0, requests = 0;
    if (ARV_IS_GV_STREAM(cam->stream)) {
      missing = arv_stream_get_info_uint64_by_name(cam->stream, "n_missing_packets");
      resent = arv_stream_get_info_uint64_by_name(cam->stream, "n_resent_packets");
      requests = arv_stream_get_info_uint64_by_name(cam->stream, "n_resend_requests");
    }
    std::lock_guard<std::mutex> lock(stats_mutex);
    if (final) {
      cam->final_underruns = underruns - std::min<std::uint64_t>(underruns, cam->base_underruns);
      cam->final_missing = missing;
      cam->final_resent = resent;
      cam->final_resend_requests = requests;
      cam->final_valid = true;
    } else {
      cam->base_underruns = underruns;
    }
  }
}

void CameraArray::Impl::Start(FramesetSink s) {
  if (running) throw InputError("the cameras are already streaming");
  for (auto& cam : cams) {
    if (cam->reaper.joinable()) cam->reaper.join();  // a camera lost in an earlier run
    if (!cam->camera)
      throw InputError("camera " + cam->spec.name + " (serial " + cam->spec.serial +
                       ") was lost in the previous recording; open the cameras again");
  }
  {
    std::lock_guard<std::mutex> lock(loss_mutex);
    stopping = false;
  }
  sink = std::move(s);
  const int n = opt.profile.buffers_per_camera;
  AssemblerOptions ao;
  ao.camera_count = int(cams.size());
  ao.by_trigger = by_trigger;
  ao.period_ns = 1e9 / frame_rate;
  ao.window = opt.profile.group_window;
  ao.timeout_ns = std::uint64_t(opt.profile.frameset_timeout_ms * 1e6);
  ao.max_open = std::max(1, n - 3);  // keep a few buffers with every stream
  assembler = std::make_unique<FramesetAssembler>(ao);
  if (opt.profile.trigger == TriggerMode::kSoftware && !opt.simulated) clock.ResetIssued();
  else clock.ResetGrid(1e9 / frame_rate);
  {
    std::lock_guard<std::mutex> lock(stats_mutex);
    counts = FramesetCounts{};
    has_last_seq = false;
    assembler_counts.assign(cams.size(), AssemblerCameraCounts{});
    sink_error.clear();
    losses.clear();
    for (auto& cam : cams) {
      cam->lost = false;
      cam->control_lost = false;
      cam->trigger_failed = false;
      cam->fps = FpsMeter{};
      cam->completed = cam->failed = cam->trigger_errors = 0;
      cam->last_failure.clear();
      cam->final_valid = false;
    }
  }
  last_closed = -1;
  seen.assign(cams.size(), false);
  missing_counted.assign(cams.size(), 0);
  first_seq.assign(cams.size(), 0);
  warm = false;
  start_seq = 0;
  queue.clear();
  queue_done = false;
  stop_collect = false;
  stop_trigger = false;

  for (auto& cam : cams) {
    GError* err = nullptr;
    cam->stream = arv_camera_create_stream(cam->camera, &Impl::StreamCallback, cam.get(), &err);
    if (!cam->stream) {
      const std::string e = aravis::TakeError(&err);
      for (auto& other : cams) {  // nothing was pushed yet: the buffers are still ours
        for (ArvBuffer* b : other->buffers) g_object_unref(b);
        other->buffers.clear();
        if (other->stream) g_object_unref(other->stream);
        other->stream = nullptr;
      }
      throw InputError("camera " + cam->spec.name + " (serial " + cam->spec.serial + "): cannot open its stream: " + e);
    }
    aravis::ConfigureGvStream(cam->stream, opt.profile);
    cam->buffers.clear();
    for (int i = 0; i < n; ++i)
      cam->buffers.push_back(arv_buffer_new_full(cam->buffer_bytes, cam->pool + std::size_t(i) * cam->stride,
                                                 reinterpret_cast<void*>(std::uintptr_t(i + 1)), nullptr));
  }
  running = true;
  started = Clock::now();
  for (auto& cam : cams) cam->last_arrival_ns = SteadyNs();
  collector = std::thread([this] { CollectorLoop(); });
  delivery = std::thread([this] { DeliveryLoop(); });
  // A stream thread counts an underrun for every frame slot it finds no buffer: count from the
  // moment each stream has its buffers.
  for (auto& cam : cams) {
    for (ArvBuffer* b : cam->buffers) {
      internal::HandOffRelease(b);
      arv_stream_push_buffer(cam->stream, b);
    }
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(cam->stream, &completed, &failures, &underruns);
    std::lock_guard<std::mutex> lock(stats_mutex);
    cam->base_underruns = underruns;
  }
  for (auto& cam : cams) {
    GError* err = nullptr;
    arv_camera_start_acquisition(cam->camera, &err);
    const std::string e = aravis::TakeError(&err);
    if (!e.empty()) {
      Stop();
      throw InputError("camera " + cam->spec.name + " (serial " + cam->spec.serial + "): cannot start acquisition: " + e);
    }
  }
  if (opt.profile.trigger == TriggerMode::kSoftware && !opt.simulated) {
    for (auto& cam : cams) {
      if (cam->trigger_thread.joinable()) cam->trigger_thread.join();  // of a camera lost in an earlier run
      cam->trigger_pending = cam->trigger_busy = cam->trigger_stop = false;
      Cam* c = cam.get();
      cam->trigger_thread = std::thread([this, c] { CameraTriggerLoop(*c); });
    }
    trigger = std::thread([this] { TriggerLoop(); });
  }
}

void CameraArray::Impl::CameraTriggerLoop(Cam& cam) {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(cam.trigger_mutex);
      cam.trigger_cv.wait(lock, [&] { return cam.trigger_pending || cam.trigger_stop; });
      if (cam.trigger_stop) return;
      cam.trigger_pending = false;
      cam.trigger_busy = true;
    }
    GError* err = nullptr;
    arv_camera_software_trigger(cam.camera, &err);
    const bool failed = !aravis::TakeError(&err).empty();
    if (failed) {
      cam.trigger_failed = true;
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++cam.trigger_errors;
      cam.last_failure = "software trigger not acknowledged";
    }
    std::lock_guard<std::mutex> lock(cam.trigger_mutex);
    cam.trigger_busy = false;
  }
}

void CameraArray::Impl::TriggerLoop() {
  const auto period = std::chrono::nanoseconds(std::int64_t(1e9 / opt.profile.frame_rate));
  const auto wait = std::chrono::milliseconds(
      std::int64_t(std::max(4e3 / opt.profile.frame_rate, opt.profile.frameset_timeout_ms + 50)));
  auto next = Clock::now();
  for (std::int64_t k = 0; !stop_trigger; ++k) {
    std::this_thread::sleep_until(next);
    if (stop_trigger) break;
    if (opt.profile.lock_step && k > 0) {
      // One frame per trigger: the next trigger waits until every camera answered this one.
      std::unique_lock<std::mutex> lock(step_mutex);
      step_cv.wait_for(lock, wait, [&] { return last_closed >= k - 1 || stop_trigger.load(); });
      if (stop_trigger) break;
    }
    clock.RecordTrigger(HostRealtimeNs());
    for (auto& cam : cams) {
      if (cam->lost) continue;  // it is out of the take
      bool skipped = false;
      {
        std::lock_guard<std::mutex> lock(cam->trigger_mutex);
        // Still waiting for the previous trigger's acknowledge: this trigger is lost for it.
        if (cam->trigger_busy || cam->trigger_pending) skipped = true;
        else cam->trigger_pending = true;
      }
      if (skipped) {
        std::lock_guard<std::mutex> lock(stats_mutex);
        ++cam->trigger_errors;
        cam->last_failure = "software trigger skipped: the previous one was not acknowledged yet";
      } else {
        cam->trigger_cv.notify_one();
      }
    }
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      ++counts.triggers;
    }
    next += period;
    const auto now = Clock::now();
    if (next < now) next = now;
  }
}

void CameraArray::Impl::HandleBuffer(Cam& cam, ArvBuffer* b, std::vector<AssembledFrameset>* closed,
                                     std::vector<RejectedFrame>* rejected) {
  const auto slot = reinterpret_cast<std::uintptr_t>(arv_buffer_get_user_data(b));
  if (slot == 0 || slot > cam.buffers.size()) return;  // not ours; never happens
  const std::uint32_t idx = std::uint32_t(slot - 1);
  cam.last_arrival_ns = SteadyNs();
  cam.trigger_failed = false;
  ArvBufferStatus status = arv_buffer_get_status(b);
  std::string failure;
  bool ok = status == ARV_BUFFER_STATUS_SUCCESS;
  if (ok && (arv_buffer_get_image_width(b) != cam.spec.width || arv_buffer_get_image_height(b) != cam.spec.height ||
             std::uint32_t(arv_buffer_get_image_pixel_format(b)) != PfncCode(format))) {
    ok = false;
    failure = "unexpected image " + std::to_string(arv_buffer_get_image_width(b)) + "x" +
              std::to_string(arv_buffer_get_image_height(b));
  } else if (!ok) {
    failure = aravis::BufferStatusName(status);
  }
  FrameMeta& m = cam.meta[idx];
  m.camera_ts = arv_buffer_get_timestamp(b);
  m.system_ts = arv_buffer_get_system_timestamp(b);
  m.frame_id = arv_buffer_get_frame_id(b);
  // A failed GigE frame whose leader packet was lost keeps the system timestamp of the buffer's
  // previous use (or 0); the time it was popped is then the best arrival time there is.
  const std::uint64_t popped_ns = HostRealtimeNs();
  if (!ok || m.system_ts == 0 || m.system_ts > popped_ns) m.system_ts = popped_ns;
  {
    std::lock_guard<std::mutex> lock(stats_mutex);
    if (ok) {
      ++cam.completed;
      cam.fps.Add(m.camera_ts);
    } else {
      ++cam.failed;
      cam.last_failure = failure;
    }
  }
  FrameArrival a;
  a.camera = cam.index;
  a.timestamp_ns = opt.profile.clock == TimestampClock::kCamera ? m.camera_ts : m.system_ts;
  if (a.timestamp_ns == 0) a.timestamp_ns = m.system_ts;  // failed GigE frames may lack a camera timestamp
  a.arrival_ns = SteadyNs();
  a.frame_id = m.frame_id;
  a.ok = ok;
  a.handle = idx;
  if (by_trigger) {
    if (opt.simulated) {
      a.trigger_seq = clock.SeqFor(m.camera_ts);  // the same function the fill used: identical seq
    } else if (opt.profile.trigger == TriggerMode::kSoftware) {
      a.trigger_seq = clock.SeqFor(m.system_ts);
    } else {
      clock.SetEpochOnce(a.timestamp_ns);
      a.trigger_seq = clock.SeqFor(a.timestamp_ns);
    }
  }
  const std::size_t before = rejected->size();
  assembler->Add(a, closed, rejected);
  if (!seen[std::size_t(cam.index)] && assembler->LatestSeq(cam.index, &first_seq[std::size_t(cam.index)]))
    seen[std::size_t(cam.index)] = true;
  // A rejected frame's buffer goes back at once; a placed one, filled or failed, when its frameset
  // has been delivered (Release): the delivery thread reads the slot's metadata until then.
  if (rejected->size() > before) {
    internal::HandOffRelease(b);
    arv_stream_push_buffer(cam.stream, b);
  }
  rejected->clear();
}

void CameraArray::Impl::Release(const AssembledFrameset& fs) {
  for (std::size_t c = 0; c < fs.state.size(); ++c) {
    if (fs.state[c] == SlotState::kMissing) continue;  // filled or failed: the slot holds a buffer
    Cam& cam = *cams[c];
    ArvBuffer* b = cam.buffers[fs.handle[c]];
    std::lock_guard<std::mutex> lock(cam.stream_mutex);
    internal::HandOffRelease(b);  // its metadata was read above; the collector writes it next
    if (cam.stream) arv_stream_push_buffer(cam.stream, b);
    else g_object_unref(b);  // its stream is gone; the buffer is ours (the pool memory stays)
  }
}

void CameraArray::Impl::Dispatch(std::vector<AssembledFrameset>* closed) {
  if (!warm) {
    const bool all = std::all_of(seen.begin(), seen.end(), [](bool b) { return b; });
    if (all || Clock::now() - started > std::chrono::seconds(1)) {
      warm = true;
      start_seq = std::numeric_limits<std::int64_t>::min();
      for (std::size_t c = 0; c < seen.size(); ++c)
        if (seen[c]) start_seq = std::max(start_seq, first_seq[c]);
    }
  }
  for (AssembledFrameset& fs : *closed) {
    if ((!warm || fs.seq < start_seq) && !fs.Complete()) {
      {
        std::lock_guard<std::mutex> lock(stats_mutex);
        ++counts.warmup;
      }
      Release(fs);
      continue;
    }
    bool keep = true;
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      if (has_last_seq && fs.seq > last_seq + 1) counts.skipped += std::uint64_t(fs.seq - last_seq - 1);
      has_last_seq = true;
      last_seq = fs.seq;
      counts.max_spread_ms = std::max(counts.max_spread_ms, double(fs.spread_ns) * 1e-6);
      for (std::size_t c = 0; c < fs.state.size(); ++c) missing_counted[c] += fs.state[c] == SlotState::kMissing;
      if (fs.Complete()) ++counts.complete;
      else if (opt.profile.keep_incomplete) ++counts.incomplete_kept;
      else {
        ++counts.incomplete_dropped;
        keep = false;
      }
    }
    {
      std::lock_guard<std::mutex> lock(step_mutex);
      last_closed = std::max(last_closed, fs.seq);
    }
    step_cv.notify_all();
    if (!keep) {
      Release(fs);
      continue;
    }
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      queue.push_back(std::move(fs));
    }
    queue_cv.notify_one();
  }
  closed->clear();
}

void CameraArray::Impl::CheckForLostCameras(std::vector<AssembledFrameset>* closed) {
  const std::uint64_t now = SteadyNs();
  const double timeout_s = std::max({opt.camera_lost_timeout_s, 5.0 / frame_rate, opt.profile.frameset_timeout_ms * 1e-3});
  const auto timeout_ns = std::uint64_t(timeout_s * 1e9);
  std::uint64_t newest = 0;  // the latest delivery of a camera still in the take
  for (auto& cam : cams)
    if (!cam->lost) newest = std::max(newest, cam->last_arrival_ns);
  std::lock_guard<std::mutex> loss_lock(loss_mutex);
  if (stopping) return;
  for (auto& cam : cams) {
    if (cam->lost) continue;
    const std::uint64_t silent_ns = now > cam->last_arrival_ns ? now - cam->last_arrival_ns : 0;
    // Before its first frame a camera gets longer (the first trigger, a slow stream start).
    const std::uint64_t limit_ns = seen[std::size_t(cam->index)] ? timeout_ns : std::max<std::uint64_t>(timeout_ns, 3'000'000'000ull);
    std::string reason;
    char buf[160];
    if (cam->control_lost) {
      reason = "the camera no longer grants this computer control; its heartbeat lapsed";
    } else if (silent_ns >= limit_ns && (cam->trigger_failed || newest > cam->last_arrival_ns + limit_ns / 2)) {
      // Silent while the others deliver (or while its triggers go unanswered): not a pause of the
      // whole studio (a stopped hardware trigger), which no camera is blamed for.
      std::snprintf(buf, sizeof buf, "it delivered nothing for %.1f s while the other cameras did%s", silent_ns * 1e-9,
                    cam->trigger_failed ? " and it did not acknowledge its trigger" : "");
      reason = buf;
    } else {
      continue;
    }
    cam->lost = true;
    CameraLoss loss;
    loss.camera = cam->index;
    loss.name = cam->spec.name;
    loss.serial = cam->spec.serial;
    std::int64_t latest = 0;
    if (assembler->LatestSeq(cam->index, &latest)) loss.at_seq = latest + 1;
    else loss.at_seq = assembler->any_closed() ? assembler->last_closed_seq() + 1 : 0;
    const auto since_start = [&](std::uint64_t t) {
      const auto s0 = std::uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(started.time_since_epoch()).count());
      return t > s0 ? double(t - s0) * 1e-9 : 0.0;
    };
    loss.last_frame_s = seen[std::size_t(cam->index)] ? since_start(cam->last_arrival_ns) : 0.0;
    loss.detected_s = since_start(now);
    loss.reason = reason;
    assembler->SetLost(cam->index, closed);
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      losses.push_back(loss);
    }
    if (!opt.simulated) {
      Cam* c = cam.get();
      cam->reaper = std::thread([this, c] { ReleaseLostCamera(*c); });
    }
    if (opt.on_camera_lost) {
      try {
        opt.on_camera_lost(loss);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(stats_mutex);
        if (sink_error.empty()) sink_error = e.what();
      }
    }
  }
}

void CameraArray::Impl::ReleaseLostCamera(Cam& cam) {
  {
    std::lock_guard<std::mutex> lock(cam.trigger_mutex);
    cam.trigger_stop = true;
  }
  cam.trigger_cv.notify_one();
  if (cam.trigger_thread.joinable()) cam.trigger_thread.join();  // after its unanswered trigger times out
  SnapshotCamera(cam, true);
  ArvStream* stream = nullptr;
  {
    std::lock_guard<std::mutex> lock(cam.stream_mutex);
    stream = cam.stream;
    cam.stream = nullptr;
  }
  // Frees the buffers still queued in it; those in framesets are freed by Release.
  if (stream) g_object_unref(stream);
  if (cam.camera && cam.control_lost_handler) g_signal_handler_disconnect(arv_camera_get_device(cam.camera), cam.control_lost_handler);
  cam.control_lost_handler = 0;
  if (cam.camera) g_object_unref(cam.camera);
  cam.camera = nullptr;
}

void CameraArray::Impl::CollectorLoop() {
  std::vector<AssembledFrameset> closed;
  std::vector<RejectedFrame> rejected;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(wake_mutex);
      // The callback fires just before Aravis queues the buffer, so a short timeout picks up
      // anything a notification raced past.
      wake_cv.wait_for(lock, std::chrono::milliseconds(2),
                       [&] { return pending.load() > 0 || stop_collect.load(); });
      pending = 0;
    }
    const bool last_round = stop_collect;
    for (auto& cam : cams)
      if (!cam->lost)  // a lost camera is out of the take; its stream is being released
        while (ArvBuffer* b = arv_stream_try_pop_buffer(cam->stream)) {
          internal::HandOffAcquire(b);
          HandleBuffer(*cam, b, &closed, &rejected);
        }
    if (!last_round && !opt.simulated) CheckForLostCameras(&closed);  // in-process cameras cannot vanish
    assembler->Advance(SteadyNs(), &closed);
    Dispatch(&closed);
    if (last_round) {
      // Framesets still open now were cut by the stop: complete ones are delivered, partial
      // ones were in flight (their cameras would have delivered), so they are not losses.
      std::vector<AssembledFrameset> cut;
      assembler->Flush(&cut);
      for (AssembledFrameset& fs : cut)
        if (fs.Complete()) {
          closed.push_back(std::move(fs));
        } else {
          {
            std::lock_guard<std::mutex> lock(stats_mutex);
            ++counts.cut_at_stop;
          }
          Release(fs);
        }
      Dispatch(&closed);
    }
    {
      std::lock_guard<std::mutex> lock(stats_mutex);
      assembler_counts = assembler->counts();
    }
    if (last_round) break;
  }
  {
    std::lock_guard<std::mutex> lock(queue_mutex);
    queue_done = true;
  }
  queue_cv.notify_all();
}

void CameraArray::Impl::DeliveryLoop() {
  // Writing may block in the kernel (page cache, disk): never at real-time priority, where it
  // could hold up the stream threads; a writer that falls behind only uses up buffers.
  int policy = 0;
  sched_param sp{};
  if (pthread_getschedparam(pthread_self(), &policy, &sp) == 0 && policy != SCHED_OTHER) {
    sp.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), -10);
  }
  FramesetView view;
  view.frames.resize(cams.size());
  for (;;) {
    AssembledFrameset fs;
    {
      std::unique_lock<std::mutex> lock(queue_mutex);
      queue_cv.wait(lock, [&] { return !queue.empty() || queue_done; });
      if (queue.empty()) break;
      fs = std::move(queue.front());
      queue.pop_front();
    }
    view.seq = fs.seq;
    view.timestamp_ns = fs.timestamp_ns;
    view.spread_ns = fs.spread_ns;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      FrameView& f = view.frames[c];
      f = FrameView{};
      f.state = fs.state[c];
      if (f.state == SlotState::kMissing) continue;
      const FrameMeta& m = cams[c]->meta[fs.handle[c]];
      f.camera_timestamp_ns = m.camera_ts;
      f.system_timestamp_ns = m.system_ts;
      f.frame_id = m.frame_id;
      if (f.state == SlotState::kFilled) {
        f.data = cams[c]->pool + std::size_t(fs.handle[c]) * cams[c]->stride;
        f.bytes = cams[c]->frame_bytes;
      }
    }
    try {
      if (sink) sink(view);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(stats_mutex);
      if (sink_error.empty()) sink_error = e.what();
    }
    Release(fs);
  }
}

void CameraArray::Impl::Stop() {
  if (!running) return;
  {
    std::lock_guard<std::mutex> lock(loss_mutex);
    stopping = true;  // from here on no camera is declared lost: the set below stays fixed
  }
  stop_trigger = true;
  step_cv.notify_all();
  if (trigger.joinable()) trigger.join();
  for (auto& cam : cams) {
    {
      std::lock_guard<std::mutex> lock(cam->trigger_mutex);
      cam->trigger_stop = true;
    }
    cam->trigger_cv.notify_one();
  }
  // A lost camera's trigger thread is joined by its reaper.
  for (auto& cam : cams)
    if (!cam->lost && cam->trigger_thread.joinable()) cam->trigger_thread.join();
  for (auto& cam : cams) {
    if (cam->lost) continue;  // it would not answer: each command waits for the acknowledge timeout
    GError* err = nullptr;
    arv_camera_stop_acquisition(cam->camera, &err);
    aravis::TakeError(&err);
  }
  SnapshotStreamStats(true);
  // Frames that completed just before the stop are still delivered.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  stop_collect = true;
  wake_cv.notify_all();
  if (collector.joinable()) collector.join();
  if (delivery.joinable()) delivery.join();
  {
    std::lock_guard<std::mutex> lock(stats_mutex);
    streamed_s = std::chrono::duration<double>(Clock::now() - started).count();
  }
  // Destroying a stream joins its thread and frees the buffers still queued in it; every buffer
  // is back in a stream queue by now.
  for (auto& cam : cams) {
    ArvStream* stream = nullptr;
    {
      std::lock_guard<std::mutex> lock(cam->stream_mutex);
      stream = cam->stream;
      cam->stream = nullptr;
    }
    if (stream) g_object_unref(stream);
    cam->buffers.clear();
  }
  running = false;
}

CameraArray::CameraArray(const CameraArrayOptions& options) : impl_(std::make_unique<Impl>()) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("camera setup: " + problem);
  impl_->opt = options;
  if (options.simulated) impl_->OpenSimulated();
  else impl_->OpenReal();
  impl_->Configure();
  if (options.simulated) impl_->Prepare();
}

CameraArray::~CameraArray() = default;

int CameraArray::CameraCount() const { return int(impl_->cams.size()); }
const std::vector<CameraSpec>& CameraArray::cameras() const { return impl_->opt.cameras; }
PixelFormat CameraArray::pixel_format() const { return impl_->format; }
double CameraArray::frame_rate() const { return impl_->frame_rate; }
bool CameraArray::grouped_by_trigger() const { return impl_->by_trigger; }
const std::vector<FeatureReport>& CameraArray::configuration() const { return impl_->reports; }
void CameraArray::Start(FramesetSink sink) { impl_->Start(std::move(sink)); }
void CameraArray::Stop() { impl_->Stop(); }
bool CameraArray::running() const { return impl_->running; }
const TriggerClock& CameraArray::trigger_clock() const { return impl_->clock; }

std::string CameraArray::sink_error() const {
  std::lock_guard<std::mutex> lock(impl_->stats_mutex);
  return impl_->sink_error;
}

std::vector<std::string> CameraArray::DeviceLines() const {
  std::vector<std::string> lines;
  for (const auto& cam : impl_->cams)
    lines.push_back(cam->spec.name + "  " + cam->spec.serial + "  " + cam->vendor + " " + cam->model + "  " + cam->address);
  return lines;
}

CaptureStats CameraArray::Stats() const {
  Impl& m = *impl_;
  CaptureStats s;
  struct Live {
    std::uint64_t underruns = 0, missing = 0, resent = 0, requests = 0;
  };
  std::vector<Live> live(m.cams.size());
  if (m.running)
    for (std::size_t c = 0; c < m.cams.size(); ++c) {
      std::lock_guard<std::mutex> stream_lock(m.cams[c]->stream_mutex);
      ArvStream* st = m.cams[c]->stream;
      if (!st || m.cams[c]->lost) continue;  // a lost camera's figures were kept when it was lost
      guint64 completed = 0, failures = 0, underruns = 0;
      arv_stream_get_statistics(st, &completed, &failures, &underruns);
      live[c].underruns = underruns;
      if (ARV_IS_GV_STREAM(st)) {
        live[c].missing = arv_stream_get_info_uint64_by_name(st, "n_missing_packets");
        live[c].resent = arv_stream_get_info_uint64_by_name(st, "n_resent_packets");
        live[c].requests = arv_stream_get_info_uint64_by_name(st, "n_resend_requests");
      }
    }
  std::lock_guard<std::mutex> lock(m.stats_mutex);
  s.framesets = m.counts;
  s.lost = m.losses;
  s.seconds = m.running ? std::chrono::duration<double>(Clock::now() - m.started).count() : m.streamed_s;
  for (std::size_t c = 0; c < m.cams.size(); ++c) {
    const Impl::Cam& cam = *m.cams[c];
    CameraStats cs;
    cs.name = cam.spec.name;
    cs.serial = cam.spec.serial;
    cs.completed = cam.completed;
    cs.failed = cam.failed + cam.trigger_errors;
    if (cam.final_valid && (!m.running || cam.lost)) {
      cs.underruns = cam.final_underruns;
      cs.missing_packets = cam.final_missing;
      cs.resent_packets = cam.final_resent;
      cs.resend_requests = cam.final_resend_requests;
    } else {
      cs.underruns = live[c].underruns - std::min(live[c].underruns, cam.base_underruns);
      cs.missing_packets = live[c].missing;
      cs.resent_packets = live[c].resent;
      cs.resend_requests = live[c].requests;
    }
    if (c < m.assembler_counts.size()) {
      const AssemblerCameraCounts& a = m.assembler_counts[c];
      cs.late = a.late;
      cs.duplicate = a.duplicate;
      cs.off_grid = a.off_grid;
      cs.id_gaps = a.id_gaps;
      cs.missing = m.missing_counted[c];
      cs.max_offset_ms = double(a.max_offset_ns) * 1e-6;
    }
    cs.fps = cam.fps.Fps();
    cs.last_failure = cam.last_failure;
    cs.lost = cam.lost;
    s.cameras.push_back(cs);
  }
  return s;
}

}  // namespace hullcap::capture
