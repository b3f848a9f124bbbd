# icp/: hierarchical rotation-only ICP (docs/icp.md). Sources: every .cpp here. nanoflann is confined
# to point_tree.cpp, PCL to pcl_baseline.cpp (the comparison baseline); both are private. The carver's
# readers (hull surfaces) are used by track_session.cpp only.
file(GLOB HULLCAP_ICP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME icp
  SOURCES ${HULLCAP_ICP_SOURCES}
  PUBLIC_DEPS hullcap_rigs hullcap_skeleton Eigen3::Eigen
  PRIVATE_DEPS hullcap_carve nanoflann::nanoflann TBB::tbb nlohmann_json::nlohmann_json)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pcl_baseline.cpp)
  target_link_libraries(hullcap_icp PRIVATE pcl_common pcl_kdtree pcl_search pcl_registration)
  target_include_directories(hullcap_icp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  # PCL's own headers trip GCC 12's array-bounds analysis (Eigen's umeyama on float vectors).
  set_source_files_properties(pcl_baseline.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
endif()
