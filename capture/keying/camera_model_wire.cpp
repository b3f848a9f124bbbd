#include "capture/keying/camera_model_wire.h"

#include "common/input_error.h"
#include "session/session.h"

#include <nlohmann/json.hpp>

#include <cstring>

namespace hullcap::keying {
namespace {
using ojson = nlohmann::ordered_json;

ojson MatBytes(const cv::Mat& m) {
  std::vector<std::uint8_t> bytes;
  if (!m.empty()) {
    const cv::Mat c = m.isContinuous() ? m : m.clone();
    bytes.assign(c.data, c.data + c.total() * c.elemSize());
  }
  return ojson::binary(std::move(bytes));
}

cv::Mat BytesMat(const ojson& j, int rows, int cols, const std::string& source) {
  const auto& bytes = j.get_binary();
  if (rows == 0 || cols == 0) {
    if (!bytes.empty()) throw InputError(source + ": statistics bytes without a size");
    return cv::Mat();
  }
  cv::Mat m(rows, cols, CV_32FC3);
  if (bytes.size() != m.total() * m.elemSize())
    throw InputError(source + ": " + std::to_string(bytes.size()) + " statistics bytes for " + std::to_string(cols) +
                     "x" + std::to_string(rows) + " pixels");
  std::memcpy(m.data, bytes.data(), bytes.size());
  return m;
}
}  // namespace

std::string EncodeCameraModel(int camera, const CameraModelBuild& build, const CleanPlateStats& stats) {
  const AutoTuneResult& t = build.tuning;
  ojson j;
  j["camera"] = camera;
  j["name"] = build.model.camera();
  j["width"] = build.model.width();
  j["height"] = build.model.height();
  j["tuned"] = build.tuned;
  // Doubles travel as CBOR float64 (exact); the settings as their JSON text (nlohmann prints
  // doubles so that they parse back to the same bits).
  j["tuning"] = {{"options", t.options.ToJson()},
                 {"tuned_threshold", t.tuned_threshold},
                 {"tuned_chroma", t.tuned_chroma},
                 {"plate_sigma_median", t.plate_sigma_median},
                 {"measured_threshold", t.measured_threshold},
                 {"plate_false_positive_rate", t.plate_false_positive_rate},
                 {"frame_speckle_fraction", t.frame_speckle_fraction},
                 {"frame_noise_gain", t.frame_noise_gain},
                 {"notes", t.notes}};
  if (!stats.empty() && (stats.mean.type() != CV_32FC3 || stats.stddev.type() != CV_32FC3 ||
                         stats.mean.size() != stats.stddev.size()))
    throw InputError("camera " + build.model.camera() + ": clean-plate statistics of an unexpected type");
  j["stats"] = {{"frames", stats.frames},
                {"warnings", stats.warnings},
                {"rows", stats.mean.rows},
                {"cols", stats.mean.cols},
                {"mean", MatBytes(stats.mean)},
                {"stddev", MatBytes(stats.stddev)}};
  const std::vector<std::uint8_t> cbor = ojson::to_cbor(j);
  return std::string(cbor.begin(), cbor.end());
}

CameraModelBuild DecodeCameraModel(const Session& session, int camera, const std::string& bytes,
                                   const std::string& source) {
  const Camera& cam = session.rig().cameras.at(std::size_t(camera));
  CameraModelBuild out;
  CleanPlateStats stats;
  try {
    const ojson j = ojson::from_cbor(bytes);
    if (j.at("camera").get<int>() != camera || j.at("name").get<std::string>() != cam.name ||
        j.at("width").get<int>() != cam.width || j.at("height").get<int>() != cam.height)
      throw InputError(source + ": the model is of camera " + j.at("name").get<std::string>() + ", not " + cam.name +
                       " (" + std::to_string(cam.width) + "x" + std::to_string(cam.height) + ")");
    out.tuned = j.at("tuned").get<bool>();
    const ojson& t = j.at("tuning");
    AutoTuneResult& r = out.tuning;
    r.options = KeyerOptions::FromJson(t.at("options").get<std::string>(), source);
    r.tuned_threshold = t.at("tuned_threshold").get<bool>();
    r.tuned_chroma = t.at("tuned_chroma").get<bool>();
    r.plate_sigma_median = t.at("plate_sigma_median").get<double>();
    r.measured_threshold = t.at("measured_threshold").get<double>();
    r.plate_false_positive_rate = t.at("plate_false_positive_rate").get<double>();
    r.frame_speckle_fraction = t.at("frame_speckle_fraction").get<double>();
    r.frame_noise_gain = t.at("frame_noise_gain").get<double>();
    r.notes = t.at("notes").get<std::vector<std::string>>();
    const ojson& s = j.at("stats");
    stats.frames = s.at("frames").get<int>();
    stats.warnings = s.at("warnings").get<std::vector<std::string>>();
    const int rows = s.at("rows").get<int>(), cols = s.at("cols").get<int>();
    stats.mean = BytesMat(s.at("mean"), rows, cols, source);
    stats.stddev = BytesMat(s.at("stddev"), rows, cols, source);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(source + ": not a keyer model of this hullcap build (" + e.what() + ")");
  }
  out.model = KeyerModel::Build(cam.name, cam.width, cam.height, stats, out.tuning.options,
                                HardShadowRegion(cam, session.rig().capture_volume, out.tuning.options.shadow.floor_reach));
  return out;
}

}  // namespace hullcap::keying
