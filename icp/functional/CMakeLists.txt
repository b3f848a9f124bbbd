# icp/functional/: functional joint centres from a range-of-motion trial (docs/template_builder.md,
# "Functional refinement"). Builds on the tracker (it fits the trial's frames) and refines the
# template the scan built, so it sits above both.
file(GLOB HULLCAP_FUNCTIONAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME functional
  SOURCES ${HULLCAP_FUNCTIONAL_SOURCES}
  PUBLIC_DEPS hullcap_icp hullcap_skeleton Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb nlohmann_json::nlohmann_json)
