# One test executable per *_test.cpp in this folder.
file(GLOB HULLCAP_ICP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${HULLCAP_ICP_TESTS})
  get_filename_component(name ${src} NAME_WE)
  hullcap_add_test(icp_${name} SOURCES ${src}
    DEPS hullcap_icp hullcap_skeleton hullcap_carve hullcap_session hullcap_test_support TBB::tbb nlohmann_json::nlohmann_json)
endforeach()
