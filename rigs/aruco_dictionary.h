// The names of OpenCV's predefined ArUco dictionaries ("DICT_4X4_50", ...), as board descriptions in
// calibration sessions carry them: shared by the simulated board renderer and the calibrator.
#pragma once

#include <string>

namespace hullcap {

// OpenCV's id (cv::aruco::PREDEFINED_DICTIONARY_NAME) of a predefined dictionary name, or -1.
int ArucoDictionaryId(const std::string& name);

}  // namespace hullcap
