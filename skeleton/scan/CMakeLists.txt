# skeleton/scan/: the personal template from a scan (docs/template_builder.md): the scan's hull and
# virtual views, joints, segmentation, plausibility, the scan command's session work.
file(GLOB HULLCAP_SCAN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME scan
  SOURCES ${HULLCAP_SCAN_SOURCES}
  PUBLIC_DEPS hullcap_skeleton hullcap_session Eigen3::Eigen
  PRIVATE_DEPS hullcap_carve TBB::tbb opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
