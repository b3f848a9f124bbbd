// EasyMocap's intri.yml / extri.yml (OpenCV FileStorage YAML): see rig_interchange.h.
#include "common/atomic_file.h"
#include "rigs/calibration/rig_interchange.h"
#include "common/input_error.h"

#include <opencv2/core.hpp>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace hullcap {

namespace {

std::vector<std::string> ReadNames(const cv::FileStorage& fs, const std::string& path) {
  const cv::FileNode n = fs["names"];
  if (n.empty() || !n.isSeq()) throw InputError(path + ": no list 'names' of cameras");
  std::vector<std::string> names;
  for (const cv::FileNode& e : n) {
    // Names may be written as strings or, unquoted, as numbers (EasyMocap reads both).
    if (e.isString()) names.push_back(std::string(e));
    else if (e.isInt()) names.push_back(std::to_string(int(e)));
    else if (e.isReal()) names.push_back(std::to_string(int(std::lround(double(e)))));
    else throw InputError(path + ": an entry of 'names' is neither a string nor a number");
  }
  return names;
}

cv::Mat ReadMatrix(const cv::FileStorage& fs, const std::string& key, const std::string& path, bool required) {
  const cv::FileNode n = fs[key];
  if (n.empty()) {
    if (required) throw InputError(path + ": no matrix '" + key + "'");
    return {};
  }
  // OpenCV allocates the rows x cols a matrix claims before reading its data: the claim must be
  // one its data list can fill.
  if (n.isMap()) {
    const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
    if (!rows.isInt() || !cols.isInt() || !data.isSeq() || int(rows) < 0 || int(cols) < 0 ||
        std::int64_t(int(rows)) * int(cols) > std::int64_t(data.size()))
      throw InputError(path + ": '" + key + "' claims more rows x cols than its data holds");
  }
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception&) {
    throw InputError(path + ": '" + key + "' is not an OpenCV matrix");
  }
  if (m.empty()) throw InputError(path + ": '" + key + "' is not an OpenCV matrix");
  m.convertTo(m, CV_64F);
  return m;
}

// OpenCV 4.6's YAML parser can loop forever on damaged text (a document marker run into other text),
// so the layout EasyMocap writes is checked first: "%YAML:1.0", "---", then lines of a map of named
// entries (a key and ':' at the start, or indented keys and '- ' list items).
std::string YamlLayoutProblem(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      if (line.rfind("%YAML", 0) != 0) return "line 1 must be the %YAML header";
      continue;
    }
    if (number == 2) {
      if (line != "---") return "line 2 must be '---'";
      continue;
    }
    const std::size_t start = line.find_first_not_of(' ');
    if (start == std::string::npos || line[start] == '#') continue;
    const char c = line[start];
    const bool item = c == '-' && (start + 1 == line.size() || line[start + 1] == ' ');
    const bool key = (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '"') && line.find(':') != std::string::npos;
    const bool continued = start > 0;  // an indented continuation of a flow list ("data: [ ...")
    if (!item && !key && !continued) return "line " + std::to_string(number) + " is not an entry of a YAML map";
  }
  return "";
}

cv::FileStorage Open(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": file not found");
  if (const std::string problem = YamlLayoutProblem(ReadFile(path)); !problem.empty())
    throw InputError(path + ": not an OpenCV YAML file as EasyMocap writes it (" + problem + ")");
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw InputError(path + ": not a readable OpenCV YAML file");
    // Lookups by name assert (cv::Exception) on a file whose top level is not a map.
    if (!fs.root().isMap()) throw InputError(path + ": not an OpenCV YAML file of named entries");
    return fs;
  } catch (const cv::Exception& e) {
    throw InputError(path + ": not a readable OpenCV YAML file (" + e.msg + ")");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {
    // OpenCV's YAML parser also throws standard exceptions (std::length_error) on damaged text.
    throw InputError(path + ": not a readable OpenCV YAML file");
  }
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".";  // OpenCV reads "1." as a real
  return s;
}

void WriteMat(std::ostringstream& out, const std::string& key, int rows, int cols, const double* data) {
  out << key << ": !!opencv-matrix\n  rows: " << rows << "\n  cols: " << cols << "\n  dt: d\n  data: [";
  for (int i = 0; i < rows * cols; ++i) out << (i ? ", " : "") << Num(data[i]);
  out << "]\n";
}

}  // namespace

RigImport ImportEasyMocap(const std::string& intri_path, const std::string& extri_path, const RigImportOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("import options: " + err);
  cv::FileStorage intri = Open(intri_path), extri = Open(extri_path);
  const std::vector<std::string> names = ReadNames(intri, intri_path);
  std::vector<std::string> warnings;
  Rig rig;
  for (const std::string& name : names) {
    Camera cam;
    cam.name = name;
    const cv::Mat K = ReadMatrix(intri, "K_" + name, intri_path, true);
    if (K.rows != 3 || K.cols != 3) throw InputError(intri_path + ": K_" + name + " is not a 3x3 matrix");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cam.K(r, c) = K.at<double>(r, c);
    cv::Mat dist = ReadMatrix(intri, "dist_" + name, intri_path, false);
    if (dist.empty()) dist = ReadMatrix(intri, "D_" + name, intri_path, false);
    if (!dist.empty()) {
      if (dist.total() < 4 || dist.total() > 5) {
        for (std::size_t i = 5; i < dist.total(); ++i)
          if (dist.at<double>(int(i)) != 0)
            throw InputError(intri_path + ": dist_" + name + " has " + std::to_string(dist.total()) +
                             " coefficients; only k1, k2, p1, p2, k3 are supported");
      }
      for (int i = 0; i < 5 && i < int(dist.total()); ++i) cam.dist[i] = dist.at<double>(i);
    } else {
      warnings.push_back(name + ": no distortion in " + intri_path + ", assumed none");
    }
    const cv::FileNode H = intri["H_" + name], W = intri["W_" + name];
    if (!H.empty() && !W.empty()) {
      cam.height = int(H), cam.width = int(W);
    } else if (o.width > 0 && o.height > 0) {
      cam.width = o.width, cam.height = o.height;
    } else {
      cam.width = int(std::lround(2 * cam.K(0, 2) + 1));
      cam.height = int(std::lround(2 * cam.K(1, 2) + 1));
      warnings.push_back(name + ": no H_/W_ image size in " + intri_path + "; guessed " + std::to_string(cam.width) +
                         "x" + std::to_string(cam.height) + " from the principal point (give the size to be sure)");
    }
    // Prefer the Rodrigues vector R_ (what EasyMocap reads); fall back to the matrix Rot_.
    const cv::Mat Rvec = ReadMatrix(extri, "R_" + name, extri_path, false);
    if (!Rvec.empty() && Rvec.total() == 3) {
      cam.cam_from_world_R = RotationFromRodrigues({Rvec.at<double>(0), Rvec.at<double>(1), Rvec.at<double>(2)});
    } else {
      const cv::Mat Rot = !Rvec.empty() && Rvec.total() == 9 ? Rvec : ReadMatrix(extri, "Rot_" + name, extri_path, false);
      if (Rot.empty() || Rot.total() != 9)
        throw InputError(extri_path + ": no rotation R_" + name + " (Rodrigues 3x1) or Rot_" + name + " (3x3)");
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) cam.cam_from_world_R(r, c) = Rot.at<double>(r * 3 + c);
    }
    const cv::Mat T = ReadMatrix(extri, "T_" + name, extri_path, true);
    if (T.total() != 3) throw InputError(extri_path + ": T_" + name + " is not a 3-vector");
    cam.cam_from_world_t = Eigen::Vector3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
    rig.cameras.push_back(cam);
  }
  return FinishImportedRig(rig, o, "m", intri_path, warnings);
}

void ExportEasyMocap(const Rig& rig, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir + ": cannot create the folder (" + ec.message() + ")");
  std::ostringstream intri, extri;
  intri << "%YAML:1.0\n---\nnames:\n";
  extri << "%YAML:1.0\n---\nnames:\n";
  for (const Camera& c : rig.cameras) {
    intri << "  - \"" << c.name << "\"\n";
    extri << "  - \"" << c.name << "\"\n";
  }
  for (const Camera& c : rig.cameras) {
    double K[9];
    for (int i = 0; i < 9; ++i) K[i] = c.K(i / 3, i % 3);
    WriteMat(intri, "K_" + c.name, 3, 3, K);
    WriteMat(intri, "dist_" + c.name, 1, 5, c.dist.data());
    intri << "H_" << c.name << ": " << c.height << "\nW_" << c.name << ": " << c.width << "\n";
    const Eigen::Vector3d r = RodriguesFromRotation(c.cam_from_world_R);
    double R[9];
    for (int i = 0; i < 9; ++i) R[i] = c.cam_from_world_R(i / 3, i % 3);
    WriteMat(extri, "R_" + c.name, 3, 1, r.data());
    WriteMat(extri, "Rot_" + c.name, 3, 3, R);
    WriteMat(extri, "T_" + c.name, 3, 1, c.cam_from_world_t.data());
  }
  WriteFileAtomically((std::filesystem::path(dir) / "intri.yml").string(), intri.str());
  WriteFileAtomically((std::filesystem::path(dir) / "extri.yml").string(), extri.str());
}

}  // namespace hullcap
