# The simulated studio's tests: small rigs and few frames, so the whole folder runs in well under a minute.
hullcap_add_test(sim_test
  SOURCES performer_test.cpp motion_test.cpp studio_renderer_test.cpp occupancy_test.cpp simulate_test.cpp
  DEPS hullcap_sim hullcap_rigs opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json TBB::tbb)
target_include_directories(sim_test PRIVATE ${PROJECT_SOURCE_DIR})
