# capture/: acquisition (hullcap_capture, Aravis private) and, in capture/keying/, chroma keying
# (hullcap_keying). Sources of hullcap_capture: every .cpp in this folder (video files through
# OpenCV's FFmpeg backend: opencv_videoio, private).
add_subdirectory(keying)
file(GLOB HULLCAP_CAPTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME capture
  SOURCES ${HULLCAP_CAPTURE_SOURCES}
  PUBLIC_DEPS hullcap_session opencv_core
  PRIVATE_DEPS PkgConfig::ARAVIS TBB::tbb opencv_imgproc opencv_imgcodecs opencv_videoio nlohmann_json::nlohmann_json
               Threads::Threads)
