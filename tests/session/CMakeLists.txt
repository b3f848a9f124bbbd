hullcap_add_test(session_test
  SOURCES session_test.cpp occupancy_io_test.cpp
  DEPS hullcap_session opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(session_test PRIVATE HULLCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
