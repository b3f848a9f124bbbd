# capture/video_io/: the video module hullcap_video_io.so (capture/video_file.h), loaded at run time
# so that only the processes reading or writing video files load opencv_videoio and FFmpeg.
add_library(hullcap_video_io MODULE video_io_module.cpp)
set_target_properties(hullcap_video_io PROPERTIES PREFIX "" OUTPUT_NAME hullcap_video_io)
target_include_directories(hullcap_video_io PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap_video_io PRIVATE opencv_core opencv_videoio)
include(GNUInstallDirs)
install(TARGETS hullcap_video_io LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/hullcap COMPONENT Runtime)
