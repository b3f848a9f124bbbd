# One test executable per *_test.cpp in this folder.
file(GLOB HULLCAP_SKELETON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${HULLCAP_SKELETON_TESTS})
  get_filename_component(name ${src} NAME_WE)
  hullcap_add_test(skeleton_${name} SOURCES ${src}
    DEPS hullcap_skeleton hullcap_scan hullcap_sim hullcap_carve hullcap_keying hullcap_test_support opencv_imgcodecs)
endforeach()
