# session/: the session interchange format (docs/formats.md): session.json and its frames, the
# occupancy files of hulls, and the one place that names every folder and file of a session.
hullcap_add_module(NAME session
  SOURCES session.cpp session_layout.cpp silhouette_flags.cpp occupancy_io.cpp frame_stage.cpp
  PUBLIC_DEPS hullcap_rigs hullcap_common Eigen3::Eigen opencv_core
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
