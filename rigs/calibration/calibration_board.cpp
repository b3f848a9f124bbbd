#include "rigs/calibration/calibration_board.h"

#include "rigs/aruco_dictionary.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <type_traits>

namespace hullcap {

int CalibrationBoardDictionaryId(const CalibrationBoard& board) { return ArucoDictionaryId(board.dictionary); }

std::string CalibrationBoard::Check() const {
  if (ArucoDictionaryId(dictionary) < 0) return "dictionary '" + dictionary + "' is not an OpenCV predefined ArUco dictionary";
  if (squares_x < 2 || squares_y < 2) return "squares_x and squares_y must be at least 2";
  if (squares_x * squares_y < 6) return "the board needs at least 6 squares (2 inner corners)";
  if (!(square_length > 0)) return "square_length must be positive (metres)";
  if (!(marker_length > 0 && marker_length < square_length))
    return "marker_length must be positive and smaller than square_length";
  return {};
}

Eigen::Vector3d CalibrationBoard::CornerPosition(int id) const {
  const int per_row = squares_x - 1;
  return {(id % per_row + 1) * square_length, (id / per_row + 1) * square_length, 0.0};
}

CalibrationBoard ParseCalibrationBoard(const std::string& json_text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(json_text);
  } catch (const std::exception& e) {
    throw InputError(source + ": the calibration board is not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(source + ": 'calibration_board' must be a JSON object");
  CalibrationBoard b;
  auto field = [&](const char* name, auto* out) {
    if (!j.contains(name)) throw InputError(source + ": calibration_board has no field '" + name + "'");
    // nlohmann converts a number of any size to int by a plain cast (undefined for 1e22): counts
    // must be integers an int holds.
    if constexpr (std::is_same_v<std::decay_t<decltype(*out)>, int>) {
      const nlohmann::json& v = j.at(name);
      if (!v.is_number_integer() || v.get<std::int64_t>() < std::numeric_limits<int>::min() ||
          v.get<std::int64_t>() > std::numeric_limits<int>::max() ||
          (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<int>::max())))
        throw InputError(source + ": calibration_board field '" + name + "' must be an integer");
    }
    try {
      j.at(name).get_to(*out);
    } catch (const std::exception&) {
      throw InputError(source + ": calibration_board field '" + name + "' has the wrong type");
    }
  };
  std::string type = "charuco";
  if (j.contains("type")) field("type", &type);
  if (type != "charuco")
    throw InputError(source + ": calibration_board type '" + type + "' is not supported (only \"charuco\")");
  field("dictionary", &b.dictionary);
  field("squares_x", &b.squares_x);
  field("squares_y", &b.squares_y);
  field("square_length", &b.square_length);
  field("marker_length", &b.marker_length);
  if (const std::string err = b.Check(); !err.empty()) throw InputError(source + ": calibration_board: " + err);
  return b;
}

std::string CalibrationBoardToJson(const CalibrationBoard& b) {
  nlohmann::ordered_json j;
  j["type"] = "charuco";
  j["dictionary"] = b.dictionary;
  j["squares_x"] = b.squares_x;
  j["squares_y"] = b.squares_y;
  j["square_length"] = b.square_length;
  j["marker_length"] = b.marker_length;
  return j.dump();
}

Eigen::Isometry3d FloorWorldFromBoard(const CalibrationBoard& board) {
  Eigen::Isometry3d world_from_board = Eigen::Isometry3d::Identity();
  world_from_board.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  world_from_board.translation() = -(world_from_board.linear() * board.Centre());
  return world_from_board;
}

}  // namespace hullcap
