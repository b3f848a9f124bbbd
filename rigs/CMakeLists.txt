hullcap_add_module(NAME rigs
  SOURCES camera.cpp rig.cpp rig_io.cpp ring_rig.cpp session.cpp atomic_file.cpp
  PUBLIC_DEPS Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json opencv_imgcodecs)
