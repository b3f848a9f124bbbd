# Carve module tests. analytic_scene.cpp renders exact silhouettes of analytic shapes (also used by
# tests/distributed/distributed_mpi_test).
hullcap_add_test(carve_test
  SOURCES analytic_scene.cpp silhouette_view_test.cpp carver_agreement_test.cpp analytic_hull_test.cpp
          robustness_test.cpp carve_io_test.cpp point_file_header_test.cpp hull_mesh_test.cpp
  DEPS hullcap_carve hullcap_session TBB::tbb opencv_imgcodecs nlohmann_json::nlohmann_json
  TIMEOUT 300)
target_include_directories(carve_test PRIVATE ${PROJECT_SOURCE_DIR})
# Accuracy against the simulator's ground truth (true silhouettes and true occupancy).
hullcap_add_test(carve_sim_test
  SOURCES sim_hull_test.cpp
  DEPS hullcap_carve hullcap_sim hullcap_session TBB::tbb
  TIMEOUT 300)
