# Code the tests and benchmarks share that the product never runs (docs/architecture.md, "Test
# support"): the synthetic capsule body, the reader of a simulated session's ground truth, and PCL's
# per-segment rigid ICP, the baseline the tracker is compared with. PCL's registration and search
# (and through them FLANN) are linked here only, never into a product library.
hullcap_add_module(NAME test_support
  SOURCES synthetic_body.cpp ground_truth_io.cpp pcl_baseline.cpp
  PUBLIC_DEPS hullcap_skeleton hullcap_icp hullcap_session Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json pcl_common pcl_kdtree pcl_search pcl_registration)
target_include_directories(hullcap_test_support SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# PCL's own headers trip GCC 12's array-bounds analysis (Eigen's umeyama on float vectors).
set_source_files_properties(pcl_baseline.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
