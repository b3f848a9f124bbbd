# Rig calibration from ChArUco sessions, and imports/exports of other tools' calibrations
# (docs/calibration.md). OpenCV aruco/calib3d, Ceres and toml++ stay private to this library.
find_package(tomlplusplus REQUIRED)
file(GLOB HULLCAP_CALIBRATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME calibration
  SOURCES ${HULLCAP_CALIBRATION_SOURCES}
  PUBLIC_DEPS hullcap_session Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb opencv_aruco opencv_calib3d opencv_imgproc Ceres::ceres
               nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
