hullcap_add_test(rigs_test
  SOURCES camera_test.cpp rig_io_test.cpp ring_rig_test.cpp
  DEPS hullcap_rigs opencv_calib3d nlohmann_json::nlohmann_json)
target_compile_definitions(rigs_test PRIVATE HULLCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
