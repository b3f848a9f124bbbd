#include "studio_app/app_video_export.h"

#include "capture/video_file.h"
#include "carve/mesh_io.h"
#include "common/atomic_file.h"
#include "common/image_codec.h"
#include "common/image_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "studio_app/app_tracked_session.h"
#include "studio_app/report/scene_renderer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <unistd.h>

namespace hullcap::app {
namespace fs = std::filesystem;

namespace {

// Drawing colours (BGR). The skeleton is magenta: no colour of a blue-screen studio, skin or the
// green silhouette tint is near it, so it stays findable in a lossy video.
const cv::Scalar kSkeleton(255, 0, 255);
const cv::Scalar kTint(0, 200, 0);
const cv::Scalar kOutline(0, 255, 255);
const cv::Scalar kFlag(40, 40, 255);
const cv::Scalar kText(255, 255, 255);

int Even(int v) { return std::max(2, v - (v % 2)); }

void Label(cv::Mat& img, const std::string& text, cv::Point at, const cv::Scalar& colour, double scale = 0.5) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

struct Codec {
  std::string fourcc;
  std::string ext;
};

Codec CodecByName(const std::string& name) {
  if (name == "h264") return {"avc1", ".mp4"};
  if (name == "mp4v") return {"mp4v", ".mp4"};
  if (name == "mjpg") return {"MJPG", ".avi"};
  if (name == "ffv1") return {"FFV1", ".mkv"};
  return {"", ""};
}

// Opens a writer at `stem` + the codec's extension: the codec asked for, or (auto) the first of
// H.264/MP4, MPEG-4/MP4 and MJPEG/AVI that this FFmpeg build can write.
struct OpenedWriter {
  std::unique_ptr<VideoFileWriter> writer;
  std::string path, fourcc, note;
};
OpenedWriter OpenWriter(const std::string& stem, const std::string& codec, cv::Size size, double fps) {
  std::vector<std::string> tries = codec == "auto" ? std::vector<std::string>{"h264", "mp4v", "mjpg"}
                                                   : std::vector<std::string>{codec};
  OpenedWriter out;
  std::string failed;
  for (const std::string& t : tries) {
    const Codec c = CodecByName(t);
    std::unique_ptr<VideoFileWriter> w = NewVideoFileWriter();  // InputError without the video module
    const std::string path = stem + c.ext;
    if (w->Open(path, c.fourcc, fps, size)) {
      out.writer = std::move(w);
      out.path = path;
      out.fourcc = c.fourcc;
      if (!failed.empty()) out.note = "this FFmpeg cannot write " + failed + "; wrote " + c.fourcc + " " + c.ext;
      return out;
    }
    std::error_code ec;
    fs::remove(path, ec);
    failed += (failed.empty() ? "" : ", ") + c.fourcc + " " + c.ext;
  }
  throw InputError("export-video: no video codec could be opened for '" + stem + "' (tried " + failed +
                   "); is OpenCV built with FFmpeg?");
}

// The skeleton of one frame in world metres: joint centres and bones (proximal, distal).
struct WorldSkeleton {
  std::vector<Eigen::Vector3d> joints;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bones;
};
WorldSkeleton SkeletonOf(const KinematicModel& km, const TrackedFrame& t) {
  WorldSkeleton s;
  for (int j = 0; j < km.JointCount() && j < int(t.fit.world_from_joint.size()); ++j) {
    const Eigen::Isometry3d& w = t.fit.world_from_joint[std::size_t(j)];
    s.joints.push_back(w.translation());
    s.bones.emplace_back(w.translation(), w * km.BoneEndLocal(j));
  }
  return s;
}

// One camera's view of a frame, `scale` times the camera's size: the image, the silhouette tinted
// and outlined, the skeleton projected. `flags` receives what is wrong with this view.
cv::Mat CameraView(const Session& session, int camera, int frame, cv::Size size, bool silhouettes,
                   const WorldSkeleton* skeleton, std::vector<std::string>* flags) {
  const Camera& cam = session.rig().cameras[std::size_t(camera)];
  std::string err;
  cv::Mat img = session.ReadFrame(camera, frame, &err);
  cv::Mat view;
  if (img.empty()) {
    view = cv::Mat(size, CV_8UC3, cv::Scalar(60, 60, 60));
    flags->push_back(cam.name + ": no image");
    Label(view, "no image", {8, size.height / 2}, kFlag, 0.6);
  } else {
    cv::Mat mask;
    if (silhouettes) {
      const fs::path p = SessionLayout(session.dir()).SilhouettePath(cam.name, frame);
      if (fs::exists(p)) {
        const ImageRead r = ReadImageFile(p.string(), kDecodeGrey, cam.width, cam.height);
        if (r.ok()) mask = r.image > 127;
      }
    }
    if (!mask.empty()) {
      cv::Mat tinted = img.clone();
      tinted.setTo(kTint, mask);
      cv::addWeighted(img, 0.6, tinted, 0.4, 0, img);
    }
    cv::resize(img, view, size, 0, 0, cv::INTER_AREA);
    if (!mask.empty()) {
      cv::Mat small;
      cv::resize(mask, small, size, 0, 0, cv::INTER_NEAREST);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(small, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      cv::drawContours(view, contours, -1, kOutline, 1, cv::LINE_AA);
    }
  }
  if (skeleton) {
    const double sx = double(size.width) / cam.width, sy = double(size.height) / cam.height;
    auto project = [&](const Eigen::Vector3d& X, cv::Point* p) {
      Eigen::Vector2d uv;
      if (!cam.Project(X, &uv)) return false;
      *p = cv::Point(int(std::lround(uv.x() * sx)), int(std::lround(uv.y() * sy)));
      return std::abs(p->x) < 4 * size.width && std::abs(p->y) < 4 * size.height;
    };
    // Thin enough to leave the performer visible in a small tile, thick enough to survive a lossy codec.
    const int thick = std::max(1, int(std::lround(size.width / 400.0)));
    for (const auto& [a, b] : skeleton->bones) {
      cv::Point pa, pb;
      if (project(a, &pa) && project(b, &pb)) cv::line(view, pa, pb, kSkeleton, thick, cv::LINE_AA);
    }
    for (const Eigen::Vector3d& j : skeleton->joints) {
      cv::Point p;
      if (project(j, &p)) cv::circle(view, p, thick + 1, kSkeleton, cv::FILLED, cv::LINE_AA);
    }
  }
  Label(view, cam.name, {6, size.height - 8}, kText, 0.45);
  return view;
}

}  // namespace

std::string ReviewVideoOptions::Check() const {
  if (codec != "auto" && CodecByName(codec).fourcc.empty())
    return "codec must be auto, h264, mp4v, mjpg or ffv1, not '" + codec + "'";
  if (first_frame < -1) return "first_frame must be -1 (the session's first) or a frame index";
  if (frame_count == 0 || frame_count < -1) return "frame_count must be positive or -1 (to the end)";
  if (tile_width < 0 || tile_width > 8192) return "tile_width must be 0 (automatic) or up to 8192 pixels";
  if (tile_width > 0 && tile_width < 32) return "tile_width must be at least 32 pixels";
  if (fps < 0 || fps > 1000) return "fps must be 0 (the session's) or a rate up to 1000";
  if (turntable_frame < -1) return "turntable_frame must be -1 (every frame) or a frame index";
  if (turntable_steps < 1 || turntable_steps > 10000) return "turntable_steps must be in 1..10000";
  if (turntable_size < 64 || turntable_size > 4096) return "turntable_size must be in 64..4096 pixels";
  if (!(turntable_distance > 0.2)) return "turntable_distance must be more than 0.2 metres";
  return "";
}

std::string ReviewVideoResult::Summary() const {
  std::string s = "export-video: " + std::to_string(files.size()) + " video" + (files.size() == 1 ? "" : "s") + " (" +
                  codec + ", " + std::to_string(width) + "x" + std::to_string(height) + ", " + std::to_string(frames) +
                  " frames), " + std::to_string(frames_with_skeleton) + " frames with the skeleton, " +
                  std::to_string(frames_flagged) + " flagged";
  char b[32];
  std::snprintf(b, sizeof b, " (%.1f s)", seconds);
  return s + b;
}

ReviewVideoResult WriteReviewVideos(const std::string& session_dir, const ReviewVideoOptions& options) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("export-video: " + err);
  const auto t0 = std::chrono::steady_clock::now();
  const Session session = Session::Open(session_dir);
  const Rig& rig = session.rig();
  ReviewVideoResult res;

  std::vector<int> cams;
  if (options.cameras.empty()) {
    for (int c = 0; c < rig.CameraCount(); ++c) cams.push_back(c);
  } else {
    for (const std::string& n : options.cameras) {
      const int c = rig.FindCamera(n);
      if (c < 0) throw InputError("export-video: the rig of " + session_dir + " has no camera '" + n + "'");
      cams.push_back(c);
    }
  }
  const int first = options.first_frame >= 0 ? options.first_frame : session.first_frame();
  if (first < session.first_frame() || first >= session.end_frame())
    throw InputError("export-video: frame " + std::to_string(first) + " is outside the session's frames " +
                     std::to_string(session.first_frame()) + ".." + std::to_string(session.end_frame() - 1));
  const int end = options.frame_count < 0 ? session.end_frame() : std::min(session.end_frame(), first + options.frame_count);

  // The tracked skeleton, when the session was tracked.
  std::unique_ptr<TrackedSession> tracked;
  std::map<int, const TrackedFrame*> by_frame;
  if (options.skeleton) {
    const fs::path tdir = options.tracking_dir.empty() ? fs::path(SessionLayout(session_dir).TrackingDir()) : fs::path(options.tracking_dir);
    if (fs::exists(tdir / "tracking.json")) {
      tracked = std::make_unique<TrackedSession>(
          LoadTrackedSession(session, options.tracking_dir, options.template_path, "export-video"));
      for (const TrackedFrame& t : tracked->frames) by_frame[t.frame] = &t;
    } else {
      res.notes.push_back("no tracking (" + (tdir / "tracking.json").string() + "): no skeleton drawn");
    }
  }
  if (options.silhouettes && !fs::exists(SessionLayout(session_dir).SilhouettesDir()))
    res.notes.push_back("no silhouettes/ folder: no silhouette overlay");

  const fs::path out_dir = options.out_dir.empty() ? fs::path(session_dir) / "review" : fs::path(options.out_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError("export-video: cannot create the folder " + out_dir.string() + " (" + ec.message() + ")");
  const double fps = options.fps > 0 ? options.fps : session.info().fps;

  // A frame's status line and whether it is flagged.
  auto frame_status = [&](int frame, std::string* line) {
    auto it = by_frame.find(frame);
    if (!tracked) return false;
    if (it == by_frame.end()) {
      *line = "not tracked";
      return true;
    }
    const TrackedFrame& t = *it->second;
    if (t.fit.status == FitStatus::kOk) return false;
    *line = std::string("fit ") + ToString(t.fit.status) + (t.fit.reason.empty() ? "" : ": " + t.fit.reason);
    return true;
  };
  auto skeleton_of = [&](int frame, WorldSkeleton* s) {
    auto it = by_frame.find(frame);
    if (!tracked || it == by_frame.end() || it->second->fit.world_from_joint.empty()) return false;
    *s = SkeletonOf(tracked->body.model, *it->second);
    return true;
  };

  if (options.turntable) {
    const std::vector<int> frames = [&] {
      std::vector<int> f;
      if (options.turntable_frame >= 0) {
        if (options.turntable_frame < session.first_frame() || options.turntable_frame >= session.end_frame())
          throw InputError("export-video: the turntable frame " + std::to_string(options.turntable_frame) +
                           " is outside the session's frames " + std::to_string(session.first_frame()) + ".." +
                           std::to_string(session.end_frame() - 1));
        f.assign(std::size_t(options.turntable_steps), options.turntable_frame);
      } else {
        for (int i = first; i < end; ++i) f.push_back(i);
      }
      return f;
    }();
    const int size = Even(options.turntable_size);
    OpenedWriter w = OpenWriter((out_dir / "turntable").string(), options.codec, {size, size}, fps);
    res.codec = w.fourcc;
    res.codec_note = w.note;
    const fs::path tmp = out_dir / (".turntable_" + std::to_string(::getpid()) + ".png");
    int previous = -1;
    report::Scene scene;
    Eigen::Vector3d centre = 0.5 * (rig.capture_volume.min + rig.capture_volume.max);
    centre.z() = 0.95;
    std::string line;
    bool flagged = false, with_skeleton = false;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const int frame = frames[i];
      if (frame != previous) {
        previous = frame;
        scene = report::Scene();
        const fs::path mesh_path = SessionLayout(session_dir).Hulls().Mesh(frame);
        WorldSkeleton s;
        with_skeleton = skeleton_of(frame, &s);
        if (fs::exists(mesh_path)) {
          const HullMesh mesh = LoadMesh(mesh_path.string());
          report::SceneMesh sm;
          sm.vertices = mesh.vertices;
          sm.triangles = mesh.triangles;
          sm.opacity = with_skeleton ? 0.45 : 1.0;
          scene.meshes.push_back(sm);
        }
        if (with_skeleton) {
          report::SceneBones bones;
          bones.bones = s.bones;
          bones.colour = Eigen::Vector3d(1.0, 0.0, 1.0);
          bones.radius = 0.018;  // seen through the half-transparent hull
          scene.skeletons.push_back(bones);
          centre = Eigen::Vector3d(s.joints[0].x(), s.joints[0].y(), 0.95);
        }
        line.clear();
        flagged = frame_status(frame, &line);
        if (scene.meshes.empty() && !with_skeleton) {
          flagged = true;
          line = line.empty() ? "no hull and no pose" : line + "; no hull";
        }
        res.frames_with_skeleton += with_skeleton;
        res.frames_flagged += flagged;
      }
      const double az = options.turntable_frame >= 0 ? -90.0 + 360.0 * double(i) / double(frames.size())
                                                     : -90.0 + options.turntable_deg_per_frame * double(i);
      const report::SceneView view{"turntable", az, 12.0, options.turntable_distance, centre};
      report::RenderScenePng(scene, view, size, size, tmp.string());
      cv::Mat img = ReadImageFile(tmp.string(), kDecodeColour, 0, 0).image;
      if (img.empty() || img.cols != size || img.rows != size)
        throw InputError("export-video: the turntable picture of frame " + std::to_string(frame) + " could not be rendered");
      Label(img, "frame " + std::to_string(frame), {8, 22}, kText, 0.6);
      if (flagged) {
        Label(img, line, {8, 44}, kFlag, 0.45);
        cv::rectangle(img, {0, 0}, {size - 1, size - 1}, kFlag, 3);
      }
      w.writer->Write(img);
      ++res.frames;
      if (options.progress) options.progress(int(i) + 1, int(frames.size()));
    }
    fs::remove(tmp, ec);
    w.writer->Close();
    res.files.push_back(w.path);
    res.width = res.height = size;
  } else {
    // Tile size: from the first camera's aspect.
    const Camera& c0 = rig.cameras[std::size_t(cams[0])];
    const bool grid = options.layout == ReviewLayout::kGrid;
    const int tw = Even(options.tile_width > 0 ? options.tile_width : grid ? std::min(c0.width, 400) : c0.width);
    const int th = Even(int(std::lround(double(tw) * c0.height / c0.width)));
    const int ncols = grid ? int(std::ceil(std::sqrt(double(cams.size())))) : 1;
    const int nrows = grid ? int((cams.size() + std::size_t(ncols) - 1) / std::size_t(ncols)) : 1;
    const int header = 28;
    const cv::Size frame_size(ncols * tw, header + nrows * th);
    std::vector<OpenedWriter> writers;
    if (grid) {
      writers.push_back(OpenWriter((out_dir / "grid").string(), options.codec, frame_size, fps));
    } else {
      for (int c : cams) writers.push_back(OpenWriter((out_dir / rig.cameras[std::size_t(c)].name).string(), options.codec, frame_size, fps));
    }
    res.codec = writers[0].fourcc;
    res.codec_note = writers[0].note;
    for (int frame = first; frame < end; ++frame) {
      WorldSkeleton s;
      const bool with_skeleton = skeleton_of(frame, &s);
      std::string line;
      const bool fit_flagged = frame_status(frame, &line);
      std::vector<cv::Mat> views(cams.size());
      std::vector<std::vector<std::string>> view_flags(cams.size());
      for (std::size_t i = 0; i < cams.size(); ++i)
        views[i] = CameraView(session, cams[i], frame, {tw, th}, options.silhouettes, with_skeleton ? &s : nullptr,
                              &view_flags[i]);
      bool any_flag = fit_flagged;
      for (const auto& f : view_flags) any_flag |= !f.empty();
      res.frames_with_skeleton += with_skeleton;
      res.frames_flagged += any_flag;
      auto compose = [&](std::size_t from, std::size_t to, const std::vector<std::string>& flags) {
        cv::Mat canvas(frame_size, CV_8UC3, cv::Scalar(20, 20, 20));
        for (std::size_t i = from; i < to; ++i) {
          const int k = int(i - from);
          views[i].copyTo(canvas(cv::Rect((k % ncols) * tw, header + (k / ncols) * th, tw, th)));
        }
        std::string text = "frame " + std::to_string(frame) + "  (" + std::to_string(frame - first + 1) + "/" +
                           std::to_string(end - first) + ")";
        Label(canvas, text, {8, 20}, kText, 0.55);
        std::string flag_text = line;
        for (const std::string& f : flags) flag_text += (flag_text.empty() ? "" : "; ") + f;
        if (!flag_text.empty()) {
          Label(canvas, flag_text, {std::min(frame_size.width / 2, 230), 20}, kFlag, 0.45);
          cv::rectangle(canvas, {0, 0}, {frame_size.width - 1, frame_size.height - 1}, kFlag, 3);
        }
        return canvas;
      };
      if (grid) {
        std::vector<std::string> flags;
        for (const auto& f : view_flags) flags.insert(flags.end(), f.begin(), f.end());
        writers[0].writer->Write(compose(0, views.size(), flags));
      } else {
        for (std::size_t i = 0; i < views.size(); ++i) writers[i].writer->Write(compose(i, i + 1, view_flags[i]));
      }
      ++res.frames;
      if (options.progress) options.progress(frame - first + 1, end - first);
    }
    for (OpenedWriter& w : writers) {
      w.writer->Close();
      res.files.push_back(w.path);
    }
    res.width = frame_size.width;
    res.height = frame_size.height;
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace hullcap::app
