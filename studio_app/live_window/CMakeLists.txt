# The live window of `hullcap live` (VTK, PRIVATE): hull and skeleton in 3D, the camera grid, the
# counters (docs/live.md). An on-screen window needs VTK's X interactor (RenderingUI).
add_library(hullcap_live_window STATIC camera_mosaic.cpp live_view_frame.cpp live_window.cpp wrap_words.cpp)
target_include_directories(hullcap_live_window PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap_live_window PUBLIC hullcap_live hullcap_rigs hullcap_skeleton opencv_core
  PRIVATE hullcap_common opencv_imgproc nlohmann_json::nlohmann_json ${VTK_LIBRARIES} VTK::RenderingUI)
vtk_module_autoinit(TARGETS hullcap_live_window MODULES ${VTK_LIBRARIES} VTK::RenderingUI)
