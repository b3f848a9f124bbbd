# Calibration: board rendering and detection, intrinsics, pose graph, bundle adjustment, imports.
file(GLOB HULLCAP_CALIBRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${HULLCAP_CALIBRATION_TESTS})
  get_filename_component(name ${src} NAME_WE)
  hullcap_add_test(calibration_${name} SOURCES ${src}
    DEPS hullcap_calibration hullcap_sim_boards hullcap_session opencv_aruco opencv_calib3d opencv_imgcodecs
         nlohmann_json::nlohmann_json TBB::tbb
    LABELS calibration)
endforeach()
