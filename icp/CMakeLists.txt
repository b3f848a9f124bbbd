# icp/: hierarchical rotation-only ICP (docs/icp.md). Sources: every .cpp here. nanoflann is confined
# to point_tree.cpp and private. The carver's readers (hull surfaces) are used by track_session.cpp only.
file(GLOB HULLCAP_ICP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME icp
  SOURCES ${HULLCAP_ICP_SOURCES}
  PUBLIC_DEPS hullcap_session hullcap_skeleton Eigen3::Eigen
  PRIVATE_DEPS hullcap_carve nanoflann::nanoflann TBB::tbb nlohmann_json::nlohmann_json)
