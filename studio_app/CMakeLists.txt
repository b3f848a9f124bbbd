add_executable(hullcap main.cpp cmd_rig.cpp cmd_demo.cpp)
target_include_directories(hullcap PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap PRIVATE hullcap_rigs CLI11::CLI11)
