# Calibration boards in the simulated studio (docs/calibration.md): ChArUco rendering and sessions.
hullcap_add_module(NAME sim_boards
  SOURCES charuco_board.cpp board_renderer.cpp board_placements.cpp calibration_session.cpp
  PUBLIC_DEPS hullcap_session Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb opencv_aruco opencv_imgproc nlohmann_json::nlohmann_json)
# The `hullcap simulate-calibration` command uses this library (studio_app/CMakeLists.txt links it).
