# rigs/: camera geometry (cameras, rigs, their files, ring rigs, voxel grids, ArUco dictionaries).
hullcap_add_module(NAME rigs
  SOURCES aruco_dictionary.cpp camera.cpp rig.cpp rig_io.cpp ring_rig.cpp
  PUBLIC_DEPS hullcap_common Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
