# capture/: acquisition (hullcap_capture, Aravis private) and, in capture/keying/, chroma keying
# (hullcap_keying). Sources of hullcap_capture: every .cpp in this folder. Video files go through
# OpenCV's FFmpeg backend in the module capture/video_io/ (capture/video_file.h), loaded at run time.
add_subdirectory(keying)
add_subdirectory(video_io)
file(GLOB HULLCAP_CAPTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME capture
  SOURCES ${HULLCAP_CAPTURE_SOURCES}
  PUBLIC_DEPS hullcap_session opencv_core
  PRIVATE_DEPS PkgConfig::ARAVIS TBB::tbb opencv_imgproc nlohmann_json::nlohmann_json
               Threads::Threads ${CMAKE_DL_LIBS})
# Where capture/video_file.cpp looks for the video module: installed, relative to the installed bin/,
# and (for the programs of this build tree) the module built here.
include(GNUInstallDirs)
file(RELATIVE_PATH HULLCAP_VIDEO_MODULE_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/hullcap/hullcap_video_io.so)
set_source_files_properties(video_file.cpp PROPERTIES COMPILE_DEFINITIONS
  "HULLCAP_VIDEO_MODULE_FROM_BINDIR=\"${HULLCAP_VIDEO_MODULE_FROM_BINDIR}\";HULLCAP_VIDEO_MODULE_BUILD=\"$<TARGET_FILE:hullcap_video_io>\";HULLCAP_BUILD_TREE=\"${PROJECT_BINARY_DIR}\"")
add_dependencies(hullcap_capture hullcap_video_io)  # the path compiled into video_file.cpp is built with it
