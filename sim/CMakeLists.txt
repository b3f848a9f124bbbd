# The simulated studio (docs/simulator.md). Sources: every .cpp in this folder.
file(GLOB HULLCAP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(HULLCAP_SIM_SOURCES)
  hullcap_add_module(NAME sim
    SOURCES ${HULLCAP_SIM_SOURCES}
    PUBLIC_DEPS hullcap_rigs Eigen3::Eigen opencv_core
    PRIVATE_DEPS TBB::tbb opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
endif()
# Calibration targets (ChArUco boards in the studio): sim/boards/, library hullcap_sim_boards.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/boards/CMakeLists.txt)
  add_subdirectory(boards)
endif()
