add_subdirectory(report)
add_subdirectory(export)
add_subdirectory(distributed)  # with or without MPI (HULLCAP_WITH_MPI)
add_subdirectory(stream)
add_subdirectory(live_window)

# The hullcap executable: main.cpp plus one cmd_<name>.cpp per subcommand (each registers itself).
file(GLOB HULLCAP_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
file(GLOB HULLCAP_APP_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app_*.cpp)
# One stage_<name>.cpp per per-frame stage (each registers itself: stage_registry.h).
file(GLOB HULLCAP_STAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stage_*.cpp)
add_executable(hullcap main.cpp ${HULLCAP_COMMAND_SOURCES} ${HULLCAP_APP_SUPPORT} ${HULLCAP_STAGE_SOURCES})

# `hullcap --version`: the project version and the git commit, regenerated at every build
# (cmake/HullcapBuildInfo.cmake rewrites the file only when the commit changed).
set(HULLCAP_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(hullcap_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${HULLCAP_BUILD_INFO} -P ${PROJECT_SOURCE_DIR}/cmake/HullcapBuildInfo.cmake
  BYPRODUCTS ${HULLCAP_BUILD_INFO}
  COMMENT "hullcap version ${PROJECT_VERSION}: reading the git commit" VERBATIM)
target_sources(hullcap PRIVATE ${HULLCAP_BUILD_INFO})
add_dependencies(hullcap hullcap_build_info)

# The data folder (studio_app/app_data_dir.h): the installed share/hullcap relative to the installed
# bin/, and the source tree for the executable run from this build tree.
include(GNUInstallDirs)
file(RELATIVE_PATH HULLCAP_DATA_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/hullcap)
set_source_files_properties(app_data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "HULLCAP_DATA_FROM_BINDIR=\"${HULLCAP_DATA_FROM_BINDIR}\";HULLCAP_BUILD_TREE=\"${PROJECT_BINARY_DIR}\";HULLCAP_SOURCE_TREE=\"${PROJECT_SOURCE_DIR}\"")
target_include_directories(hullcap PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
# Review videos (export-video) are written, and import-video's read, through the video module loaded
# at run time (capture/video_file.h): built with the executable, never linked to it.
target_link_libraries(hullcap PRIVATE opencv_imgproc)
add_dependencies(hullcap hullcap_video_io)
# Every module library; a command uses the ones it needs (simulate-calibration: hullcap_sim_boards).
target_link_libraries(hullcap PRIVATE hullcap_session hullcap_calibration hullcap_sim hullcap_sim_boards hullcap_keying
  hullcap_capture hullcap_carve hullcap_skeleton hullcap_scan hullcap_icp hullcap_functional hullcap_export hullcap_avatar
  hullcap_report hullcap_distributed hullcap_stream hullcap_live hullcap_live_window)
