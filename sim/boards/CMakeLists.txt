# Calibration boards in the simulated studio (docs/calibration.md): ChArUco rendering and sessions.
hullcap_add_module(NAME sim_boards
  SOURCES charuco_board.cpp board_renderer.cpp board_placements.cpp calibration_session.cpp
  PUBLIC_DEPS hullcap_rigs Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb opencv_aruco opencv_imgproc nlohmann_json::nlohmann_json)
# The `hullcap simulate-calibration` command uses this library. studio_app links the module libraries
# it lists; until hullcap_sim_boards is among them, link it once the executable has been defined.
function(hullcap_link_sim_boards_into_app)
  if(TARGET hullcap)
    target_link_libraries(hullcap PRIVATE hullcap_sim_boards)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hullcap_link_sim_boards_into_app)
