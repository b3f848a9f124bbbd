// VTK is confined to this file.
#include "studio_app/live_window/live_window.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "live/latest_slot.h"
#include "studio_app/live_window/wrap_words.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3D.h>
#include <vtkImageActor.h>
#include <vtkImageData.h>
#include <vtkImageMapper3D.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkSphereSource.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTubeFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

namespace hullcap::app {

std::string LiveWindowOptions::Check() const {
  if (width < 320 || width > 8192 || height < 240 || height > 8192)
    return "width and height must be between 320x240 and 8192x8192 pixels (got " + std::to_string(width) + "x" +
           std::to_string(height) + ").";
  if (!(refresh_hz >= 1 && refresh_hz <= 240))
    return "refresh_hz must be between 1 and 240 (got " + std::to_string(refresh_hz) + ").";
  if (!(draw_budget > 0 && draw_budget <= 1))
    return "draw_budget must be more than 0 and at most 1 (got " + std::to_string(draw_budget) + ").";
  if (screenshot_after < 1) return "screenshot_after must be at least 1 frame (got " + std::to_string(screenshot_after) + ").";
  if (const std::string e = mosaic.Check(); !e.empty()) return "mosaic: " + e;
  return "";
}

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kSceneWidth = 0.62;  // of the window: the 3D view on the left, the cameras on the right
using Clock = std::chrono::steady_clock;

// While the window runs its thread is a little nicer than the pipeline's, so that when the cores
// are busy the pipeline comes first and the window draws with what is left. Restoring the priority
// may be refused to an unprivileged user; the rest of the run (joining threads) then stays nicer.
class NicerThread {
 public:
  explicit NicerThread(int increment) : tid_(pid_t(::syscall(SYS_gettid))) {
    errno = 0;
    before_ = ::getpriority(PRIO_PROCESS, id_t(tid_));
    if (errno == 0) ::setpriority(PRIO_PROCESS, id_t(tid_), before_ + increment);
  }
  ~NicerThread() { ::setpriority(PRIO_PROCESS, id_t(tid_), before_); }

 private:
  pid_t tid_;
  int before_ = 0;
};

double ThreadCpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

vtkSmartPointer<vtkTextActor> Text(int size, const double* rgb) {
  auto t = vtkSmartPointer<vtkTextActor>::New();
  t->GetTextProperty()->SetFontFamilyToCourier();
  t->GetTextProperty()->SetFontSize(size);
  t->GetTextProperty()->SetColor(rgb[0], rgb[1], rgb[2]);
  return t;
}

// Bones as line cells (two points each) and joints as points, for the tube and glyph filters.
void FillSkeleton(const LiveViewFrame& f, vtkPolyData* bones, vtkPolyData* joints) {
  vtkNew<vtkPoints> bp;
  vtkNew<vtkCellArray> lines;
  for (const auto& b : f.bones) {
    const vtkIdType a = bp->InsertNextPoint(b.first.data());
    const vtkIdType e = bp->InsertNextPoint(b.second.data());
    const vtkIdType ids[2] = {a, e};
    lines->InsertNextCell(2, ids);
  }
  bones->SetPoints(bp);
  bones->SetLines(lines);
  vtkNew<vtkPoints> jp;
  for (const Eigen::Vector3d& j : f.joints) jp->InsertNextPoint(j.data());
  joints->SetPoints(jp);
}

}  // namespace

struct LiveWindow::Impl {
  CaptureVolume volume;
  LiveWindowOptions options;
  live::LatestSlot<LiveViewFrame> slot;
  std::atomic<long long> shown{0};
  std::string screenshot_written;

  // Only on the thread in Run():
  vtkSmartPointer<vtkRenderWindow> window;
  vtkSmartPointer<vtkRenderWindowInteractor> interactor;
  vtkSmartPointer<vtkRenderer> scene, skeleton, cameras;
  vtkSmartPointer<vtkPolyData> cloud, bones, joints;
  vtkSmartPointer<vtkActor> bone_actor, joint_actor;
  vtkSmartPointer<vtkImageData> mosaic;
  vtkSmartPointer<vtkImageActor> mosaic_actor;
  vtkSmartPointer<vtkTextActor> counters, status, cameras_title;
  std::string status_text;  // what `status` shows (also in a screenshot's JSON)
  std::optional<LiveViewFrame> current;  // the frame on screen
  // The pose drawn: this frame's, or the last one when this frame has none (then marked failed).
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> drawn_bones;
  bool has_skeleton = false;
  int mosaic_w = 0, mosaic_h = 0;
  const std::function<live::LiveResult()>* figures = nullptr;
  const std::function<bool()>* source_done = nullptr;
  bool source_ended = false;
  std::string error;
  Clock::time_point last_counters;
  int timer_id = -1;
  // What drawing costs this thread (CPU time): building a frame's picture, and the renders.
  double show_cpu_s = 0, render_cpu_s = 0;
  long long renders = 0;
  Clock::time_point next_draw;  // the draw budget: no frame drawn before

  void Build();
  void OnTimer();
  void Show(LiveViewFrame f);
  void ShowMosaic(const LiveViewFrame& f);
  void UpdateCounters();
  void WriteScreenshot();
};

void LiveWindow::Impl::Build() {
  window = vtkSmartPointer<vtkRenderWindow>::New();
  window->SetSize(options.width, options.height);
  window->SetWindowName(options.title.c_str());
  window->SetMultiSamples(0);  // llvmpipe and modest GPUs: the live rate before smooth edges
  window->SetNumberOfLayers(2);

  scene = vtkSmartPointer<vtkRenderer>::New();
  scene->SetViewport(0, 0, kSceneWidth, 1);
  scene->SetBackground(0.10, 0.11, 0.13);
  scene->SetBackground2(0.22, 0.24, 0.28);
  scene->GradientBackgroundOn();
  scene->SetLayer(0);
  // The skeleton on a layer above the hull, sharing its camera: the bones inside the body stay visible.
  skeleton = vtkSmartPointer<vtkRenderer>::New();
  skeleton->SetViewport(0, 0, kSceneWidth, 1);
  skeleton->SetLayer(1);
  skeleton->InteractiveOff();
  skeleton->SetActiveCamera(scene->GetActiveCamera());
  cameras = vtkSmartPointer<vtkRenderer>::New();
  cameras->SetViewport(kSceneWidth, 0, 1, 1);
  cameras->SetBackground(0.06, 0.06, 0.07);
  cameras->SetLayer(0);
  cameras->InteractiveOff();
  window->AddRenderer(scene);
  window->AddRenderer(skeleton);
  window->AddRenderer(cameras);

  // The hull's surface points, coloured by height.
  cloud = vtkSmartPointer<vtkPolyData>::New();
  {
    vtkNew<vtkLookupTable> lut;
    lut->SetHueRange(0.62, 0.50);  // blue at the floor to cyan at the head: never the skeleton's colours
    lut->SetSaturationRange(0.55, 0.45);
    lut->SetValueRange(0.75, 0.98);
    lut->Build();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(cloud);
    mapper->SetLookupTable(lut);
    mapper->SetScalarRange(volume.min.z(), volume.max.z());
    mapper->ScalarVisibilityOn();
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetPointSize(2);
    actor->GetProperty()->LightingOff();
    scene->AddActor(actor);
  }
  // The floor grid (z = 0, every 0.5 m over the capture volume and a margin).
  {
    vtkNew<vtkPoints> p;
    vtkNew<vtkCellArray> lines;
    const double x0 = std::floor(volume.min.x() * 2 - 1) / 2, x1 = std::ceil(volume.max.x() * 2 + 1) / 2;
    const double y0 = std::floor(volume.min.y() * 2 - 1) / 2, y1 = std::ceil(volume.max.y() * 2 + 1) / 2;
    const auto line = [&](double ax, double ay, double bx, double by) {
      const vtkIdType ids[2] = {p->InsertNextPoint(ax, ay, 0), p->InsertNextPoint(bx, by, 0)};
      lines->InsertNextCell(2, ids);
    };
    for (double x = x0; x <= x1 + 1e-9; x += 0.5) line(x, y0, x, y1);
    for (double y = y0; y <= y1 + 1e-9; y += 0.5) line(x0, y, x1, y);
    vtkNew<vtkPolyData> grid;
    grid->SetPoints(p);
    grid->SetLines(lines);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(grid);
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0.42, 0.44, 0.48);
    actor->GetProperty()->LightingOff();
    scene->AddActor(actor);
  }
  // The skeleton: bones as tubes, joints as spheres.
  bones = vtkSmartPointer<vtkPolyData>::New();
  joints = vtkSmartPointer<vtkPolyData>::New();
  {
    vtkNew<vtkTubeFilter> tube;
    tube->SetInputData(bones);
    tube->SetRadius(0.014);
    tube->SetNumberOfSides(10);
    tube->CappingOn();
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(tube->GetOutputPort());
    mapper->ScalarVisibilityOff();
    bone_actor = vtkSmartPointer<vtkActor>::New();
    bone_actor->SetMapper(mapper);
    bone_actor->GetProperty()->SetColor(LiveWindowColours::kBone[0], LiveWindowColours::kBone[1], LiveWindowColours::kBone[2]);
    bone_actor->GetProperty()->SetAmbient(0.35);
    bone_actor->VisibilityOff();
    skeleton->AddActor(bone_actor);

    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(0.024);
    sphere->SetThetaResolution(12);
    sphere->SetPhiResolution(8);
    vtkNew<vtkGlyph3D> glyphs;
    glyphs->SetInputData(joints);
    glyphs->SetSourceConnection(sphere->GetOutputPort());
    glyphs->ScalingOff();
    glyphs->OrientOff();
    vtkNew<vtkPolyDataMapper> jmapper;
    jmapper->SetInputConnection(glyphs->GetOutputPort());
    jmapper->ScalarVisibilityOff();
    joint_actor = vtkSmartPointer<vtkActor>::New();
    joint_actor->SetMapper(jmapper);
    joint_actor->GetProperty()->SetColor(LiveWindowColours::kJoint[0], LiveWindowColours::kJoint[1], LiveWindowColours::kJoint[2]);
    joint_actor->GetProperty()->SetAmbient(0.35);
    joint_actor->VisibilityOff();
    skeleton->AddActor(joint_actor);
  }
  // The camera grid: one image, updated in place.
  mosaic = vtkSmartPointer<vtkImageData>::New();
  mosaic_actor = vtkSmartPointer<vtkImageActor>::New();
  mosaic_actor->SetInputData(mosaic);
  mosaic_actor->VisibilityOff();
  cameras->AddActor(mosaic_actor);

  const double white[3] = {0.93, 0.93, 0.93}, grey[3] = {0.7, 0.7, 0.72};
  counters = Text(15, white);
  counters->SetPosition(10, 10);
  counters->GetTextProperty()->SetVerticalJustificationToTop();
  counters->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  counters->GetPositionCoordinate()->SetValue(0.015, 0.98);
  counters->SetInput("waiting for the first frame ...");
  scene->AddActor2D(counters);
  status = Text(15, white);
  status->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  status->GetPositionCoordinate()->SetValue(0.015, 0.02);
  scene->AddActor2D(status);
  cameras_title = Text(13, grey);
  cameras_title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  cameras_title->GetPositionCoordinate()->SetValue(0.03, 0.02);
  cameras_title->SetInput("cameras (silhouettes tinted)");
  cameras->AddActor2D(cameras_title);

  // A view from the front, a little above, at the capture volume's centre.
  vtkCamera* camera = scene->GetActiveCamera();
  const Eigen::Vector3d c(volume.Centre().x(), volume.Centre().y(), 0.95);
  const double az = -90 * kDeg, el = 12 * kDeg, distance = 4.6;
  const Eigen::Vector3d eye = c + distance * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  camera->SetPosition(eye.x(), eye.y(), eye.z());
  camera->SetFocalPoint(c.x(), c.y(), c.z());
  camera->SetViewUp(0, 0, 1);
  camera->SetViewAngle(35.0);
  camera->SetClippingRange(0.05, 100.0);
}

void LiveWindow::Impl::ShowMosaic(const LiveViewFrame& f) {
  if (!f.images) return;
  std::vector<cv::Mat> images;
  images.reserve(f.images->cameras.size());
  for (const FrameImage& c : f.images->cameras) images.push_back(c.image);
  const cv::Mat m = ComposeCameraMosaic(images, f.masks, options.mosaic);
  if (m.empty()) return;
  if (m.cols != mosaic_w || m.rows != mosaic_h) {
    mosaic_w = m.cols, mosaic_h = m.rows;
    mosaic->SetDimensions(mosaic_w, mosaic_h, 1);
    mosaic->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    // Fit the picture into the viewport (parallel projection, looking down -z at the image plane).
    vtkCamera* cam = cameras->GetActiveCamera();
    cam->ParallelProjectionOn();
    const double vw = (1 - kSceneWidth) * options.width, vh = options.height;
    const double scale = (double(mosaic_w) / mosaic_h > vw / vh) ? 0.5 * mosaic_w * vh / vw : 0.5 * mosaic_h;
    cam->SetParallelScale(scale * 1.04);
    cam->SetFocalPoint(0.5 * (mosaic_w - 1), 0.5 * (mosaic_h - 1), 0);
    cam->SetPosition(0.5 * (mosaic_w - 1), 0.5 * (mosaic_h - 1), 1000);
    cam->SetViewUp(0, 1, 0);
    cam->SetClippingRange(1, 2000);
    mosaic_actor->VisibilityOn();
  }
  // VTK's rows go up from the bottom, OpenCV's down from the top; BGR to RGB.
  auto* dst = static_cast<unsigned char*>(mosaic->GetScalarPointer());
  for (int y = 0; y < mosaic_h; ++y) {
    const cv::Mat src_row = m.row(mosaic_h - 1 - y);
    cv::Mat dst_row(1, mosaic_w, CV_8UC3, dst + std::size_t(y) * mosaic_w * 3);
    cv::cvtColor(src_row, dst_row, cv::COLOR_BGR2RGB);
  }
  mosaic->Modified();
}

void LiveWindow::Impl::Show(LiveViewFrame f) {
  // The hull.
  vtkNew<vtkPoints> p;
  p->SetDataTypeToFloat();
  p->SetNumberOfPoints(vtkIdType(f.points.size()));
  vtkNew<vtkFloatArray> height;
  height->SetNumberOfValues(vtkIdType(f.points.size()));
  vtkNew<vtkCellArray> verts;
  verts->AllocateExact(vtkIdType(f.points.size()), vtkIdType(f.points.size()));
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    p->SetPoint(vtkIdType(i), f.points[i].data());
    height->SetValue(vtkIdType(i), f.points[i].z());
    const vtkIdType id = vtkIdType(i);
    verts->InsertNextCell(1, &id);
  }
  cloud->SetPoints(p);
  cloud->SetVerts(verts);
  cloud->GetPointData()->SetScalars(height);
  cloud->Modified();

  // The skeleton: this frame's pose; a frame without one keeps the last pose drawn, marked failed.
  if (!f.bones.empty()) {
    FillSkeleton(f, bones, joints);
    bones->Modified();
    joints->Modified();
    drawn_bones = f.bones;
    has_skeleton = true;
  }
  const double* colour = f.flagged ? LiveWindowColours::kFailed : LiveWindowColours::kBone;
  bone_actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  bone_actor->SetVisibility(has_skeleton);
  joint_actor->SetVisibility(has_skeleton);

  ShowMosaic(f);
  char line[512];
  if (f.flagged) {
    // The whole reason, on as many lines under the 3D view as it takes (up to four).
    std::snprintf(line, sizeof line, "frame %d: FLAGGED (%s)%s", f.frame, f.status.c_str(),
                  f.bones.empty() && has_skeleton ? " [last pose shown]" : "");
    status_text = line;
    if (!f.problem.empty()) status_text += "\n" + WrapWords(f.problem, 72, 4);
    status->GetTextProperty()->SetColor(LiveWindowColours::kFailed[0], LiveWindowColours::kFailed[1], LiveWindowColours::kFailed[2]);
  } else {
    std::snprintf(line, sizeof line, "frame %d: %s, %zu hull points", f.frame, f.status.c_str(), f.points.size());
    status_text = line;
    status->GetTextProperty()->SetColor(0.93, 0.93, 0.93);
  }
  status->SetInput(status_text.c_str());
  current = std::move(f);
  ++shown;
}

void LiveWindow::Impl::UpdateCounters() {
  const live::LiveResult r = (*figures)();
  char text[512];
  std::snprintf(text, sizeof text,
                "%.1f fps   latency p50 %.0f ms  p95 %.0f ms\n"
                "frames in %d  processed %d  dropped %d  flagged %d\n"
                "stages: key %.0f  carve %.0f  track %.0f ms (mean)",
                r.fps, r.latency_ms.p50, r.latency_ms.p95, r.frames_in, r.frames_processed, r.frames_dropped,
                r.frames_flagged, r.key_ms.mean, r.carve_ms.mean, r.track_ms.mean);
  counters->SetInput(text);
  last_counters = Clock::now();
}

void LiveWindow::Impl::WriteScreenshot() {
  const std::string& path = options.screenshot;
  std::error_code ec;
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetFileName(path.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (!std::filesystem::is_regular_file(path) || std::filesystem::file_size(path, ec) == 0)
    throw InputError("live: cannot write the screenshot '" + path + "'; check that its folder is writable.");

  // What the picture shows, for a check that the skeleton is drawn where the pose puts it.
  int* size = window->GetSize();
  const auto rect = [&](vtkRenderer* r) {
    double* v = r->GetViewport();  // normalised, origin bottom left
    return nlohmann::json::array({int(std::lround(v[0] * size[0])), int(std::lround((1 - v[3]) * size[1])),
                                  int(std::lround(v[2] * size[0])), int(std::lround((1 - v[1]) * size[1]))});
  };
  vtkCamera* cam = scene->GetActiveCamera();
  const auto vec = [](const double* d) { return nlohmann::json::array({d[0], d[1], d[2]}); };
  const auto rgb = [](const double* c) {
    return nlohmann::json::array({int(std::lround(255 * c[0])), int(std::lround(255 * c[1])), int(std::lround(255 * c[2]))});
  };
  nlohmann::json j;
  j["format"] = "hullcap-live-screenshot/1";
  j["size"] = {size[0], size[1]};
  j["viewports"] = {{"scene", rect(scene)}, {"cameras", rect(cameras)}};
  j["camera"] = {{"position", vec(cam->GetPosition())}, {"focal_point", vec(cam->GetFocalPoint())},
                 {"view_up", vec(cam->GetViewUp())}, {"view_angle_deg", cam->GetViewAngle()}};
  j["colours"] = {{"bone", rgb(LiveWindowColours::kBone)}, {"failed", rgb(LiveWindowColours::kFailed)},
                  {"joint", rgb(LiveWindowColours::kJoint)},
                  {"silhouette_tint", {int(kSilhouetteTintBgr[2]), int(kSilhouetteTintBgr[1]), int(kSilhouetteTintBgr[0])}}};
  const LiveViewFrame& f = *current;
  j["frame"] = f.frame;
  j["sequence"] = f.sequence;
  j["flagged"] = f.flagged;
  j["status"] = f.status;
  j["status_text"] = status_text;  // the status line as drawn under the 3D view
  j["hull_points"] = f.points.size();
  nlohmann::json bj = nlohmann::json::array();
  for (const auto& b : drawn_bones) bj.push_back({vec(b.first.data()), vec(b.second.data())});
  j["bones"] = bj;                         // the pose drawn, world metres (proximal, distal)
  j["pose_of_frame"] = !f.bones.empty();  // false: the frame has no pose, the last one is drawn
  j["skeleton_colour"] = f.flagged ? "failed" : "bone";
  WriteFileAtomically(path + ".json", j.dump(1) + "\n");
  screenshot_written = path;
}

void LiveWindow::Impl::OnTimer() {
  try {
    bool render = false;
    const Clock::time_point start = Clock::now();
    const double t0 = ThreadCpuSeconds();
    // A frame not drawn yet waits in the slot (a newer one replaces it) until the budget allows.
    std::optional<LiveViewFrame> f;
    if (start >= next_draw) f = slot.Take();
    const bool counters_due = start - last_counters > std::chrono::milliseconds(1000) && start >= next_draw;
    if (f) {
      Show(std::move(*f));
      render = true;
    }
    // The counters with every frame drawn, and once a second when none is (the pipeline summarises
    // its figures under its lock).
    if (render || counters_due) {
      UpdateCounters();
      render = true;
    }
    const double t1 = ThreadCpuSeconds();
    show_cpu_s += t1 - t0;
    if (render) {
      window->Render();
      render_cpu_s += ThreadCpuSeconds() - t1;
      ++renders;
      // Drawing takes at most draw_budget of a core: after a draw of d CPU seconds, the next after
      // d (1/budget - 1). (CPU, not wall time: on a busy machine a draw waits for a core too.)
      const double d = ThreadCpuSeconds() - t0;
      next_draw = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(d * (1.0 / options.draw_budget - 1.0)));
    }
    // Every processed frame is offered, so the slot counts the processed frames.
    if (!options.screenshot.empty() && screenshot_written.empty() && current &&
        slot.puts() >= options.screenshot_after)
      WriteScreenshot();
    if ((*source_done)()) {
      if (std::optional<LiveViewFrame> last = slot.Take()) {  // the last frame, whatever the budget
        Show(std::move(*last));
        window->Render();
      }
      if (!options.screenshot.empty() && screenshot_written.empty() && current &&
          slot.puts() >= options.screenshot_after)
        WriteScreenshot();
      source_ended = true;
      interactor->TerminateApp();
    }
  } catch (const std::exception& e) {
    error = e.what();
    interactor->TerminateApp();
  }
}

LiveWindow::LiveWindow(const CaptureVolume& volume, const LiveWindowOptions& options) : impl_(std::make_unique<Impl>()) {
  if (const std::string e = options.Check(); !e.empty()) throw InputError("live window: " + e);
  impl_->volume = volume;
  impl_->options = options;
}

LiveWindow::~LiveWindow() = default;

void LiveWindow::Offer(LiveViewFrame frame) { impl_->slot.Put(std::move(frame)); }

LiveWindow::End LiveWindow::Run(const std::function<live::LiveResult()>& figures,
                                const std::function<bool()>& source_done) {
  Impl& m = *impl_;
  if (const char* d = std::getenv("DISPLAY"); !d || !*d)
    throw InputError("live: no X display is set (DISPLAY) for the live window; run it on the studio's desktop, "
                     "or headless with --no-window.");
  m.figures = &figures;
  m.source_done = &source_done;
  // Mesa's software renderer draws on this thread rather than on threads of its own beside the
  // pipeline's, so that the draw budget measures all of a draw (no effect with a GPU driver).
  ::setenv("LP_NUM_THREADS", "0", 0);
  const NicerThread nicer(5);
  m.Build();
  m.interactor = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  m.interactor->SetRenderWindow(m.window);
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  m.interactor->SetInteractorStyle(style);
  m.interactor->Initialize();
  vtkNew<vtkCallbackCommand> tick;
  tick->SetClientData(&m);
  tick->SetCallback([](vtkObject*, unsigned long, void* client, void*) { static_cast<Impl*>(client)->OnTimer(); });
  m.interactor->AddObserver(vtkCommand::TimerEvent, tick);
  m.timer_id = m.interactor->CreateRepeatingTimer(unsigned(std::lround(1000.0 / m.options.refresh_hz)));
  m.UpdateCounters();
  m.window->Render();
  m.interactor->Start();  // returns after TerminateApp() or when the window is closed
  m.interactor->DestroyTimer(m.timer_id);
  m.window->Finalize();
  m.interactor = nullptr;
  m.window = nullptr;
  if (!m.error.empty()) throw InputError(m.error);
  return m.source_ended ? End::kSourceDone : End::kClosed;
}

long long LiveWindow::frames_offered() const { return impl_->slot.puts(); }
std::string LiveWindow::Summary() const {
  const Impl& m = *impl_;
  char text[256];
  std::snprintf(text, sizeof text,
                "live window: %lld of %lld processed frames shown, %lld renders; on its thread %.1f ms a frame shown "
                "(camera grid, hull, skeleton) and %.1f ms a render (CPU)",
                m.shown.load(), m.slot.puts(), m.renders, m.shown > 0 ? 1e3 * m.show_cpu_s / double(m.shown) : 0.0,
                m.renders > 0 ? 1e3 * m.render_cpu_s / double(m.renders) : 0.0);
  return text;
}
long long LiveWindow::frames_shown() const { return impl_->shown; }
std::string LiveWindow::screenshot_written() const { return impl_->screenshot_written; }

}  // namespace hullcap::app
