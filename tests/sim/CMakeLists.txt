# The simulated studio's tests: small rigs and few frames, so the whole folder runs in well under a minute.
hullcap_add_test(sim_test
  SOURCES performer_test.cpp motion_test.cpp studio_renderer_test.cpp occupancy_test.cpp simulate_test.cpp
          performer_corpus_test.cpp
  DEPS hullcap_sim hullcap_session hullcap_test_support opencv_imgcodecs opencv_imgproc nlohmann_json::nlohmann_json TBB::tbb)
target_include_directories(sim_test PRIVATE ${PROJECT_SOURCE_DIR})
# Motion capture: the BVH reader and the retargeting, on the excerpts in tests/data/mocap. One test
# also reads full clips when a folder of them is at hand (HULLCAP_MOCAP_DIR), else it is skipped.
hullcap_add_test(mocap_test
  SOURCES bvh_clip_test.cpp mocap_retarget_test.cpp
  DEPS hullcap_sim hullcap_session nlohmann_json::nlohmann_json)
target_include_directories(mocap_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(mocap_test PRIVATE HULLCAP_MOCAP_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data/mocap"
                                              HULLCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
