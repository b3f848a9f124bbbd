# Report rendering (VTK offscreen, PRIVATE): scenes of hulls, skeletons and the rig; plots; HTML.
add_library(hullcap_report STATIC scene_renderer.cpp headless_display.cpp html_report.cpp)
target_include_directories(hullcap_report PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap_report PUBLIC hullcap_session Eigen3::Eigen PRIVATE ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS hullcap_report MODULES ${VTK_LIBRARIES})
