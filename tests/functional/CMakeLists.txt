# Functional joint centres on simulated range-of-motion trials (true occupancy, a few frames).
hullcap_add_test(functional_joints_test
  SOURCES functional_joints_test.cpp
  DEPS hullcap_functional hullcap_sim hullcap_carve hullcap_skeleton hullcap_scan)
target_include_directories(functional_joints_test PRIVATE ${PROJECT_SOURCE_DIR})
