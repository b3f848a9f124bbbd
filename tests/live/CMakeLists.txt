# Tests of the live pipeline (live/, docs/live.md) and the `hullcap live` command.
add_library(hullcap_live_take STATIC live_take.cpp)
target_include_directories(hullcap_live_take PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap_live_take PUBLIC hullcap_sim hullcap_carve hullcap_skeleton hullcap_session
  hullcap_test_support)

hullcap_add_test(live_pipeline_test SOURCES live_pipeline_test.cpp
  DEPS hullcap_live hullcap_live_take LABELS live TIMEOUT 300)
# Fed at 1.5 times the rate it measures: alone on the machine, so the rate holds while it runs.
hullcap_add_test(live_overload_test SOURCES live_overload_test.cpp
  DEPS hullcap_live hullcap_live_take LABELS live TIMEOUT 300 RUN_SERIAL)
# --simulated streams through fake cameras: not at the same time as the other streaming tests.
hullcap_add_test(live_command_test SOURCES live_command_test.cpp ../studio_app/command_run.cpp
  DEPS hullcap_live_take hullcap_rigs hullcap_stream nlohmann_json::nlohmann_json PkgConfig::LIBLO LABELS live TIMEOUT 300
  RESOURCE_LOCK camera_streaming)
target_compile_definitions(live_command_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(live_command_test hullcap)
hullcap_add_test(latest_slot_test SOURCES latest_slot_test.cpp DEPS hullcap_live LABELS live)
hullcap_add_test(camera_mosaic_test SOURCES camera_mosaic_test.cpp DEPS hullcap_live_window LABELS live)
hullcap_add_test(wrap_words_test SOURCES wrap_words_test.cpp DEPS hullcap_live_window LABELS live)
# The live window under a private Xvfb (the command starts it when DISPLAY is unset; the closing
# test starts one itself and closes the window through Xlib, as a window manager would).
find_package(X11 REQUIRED)
hullcap_add_test(live_window_test SOURCES live_window_test.cpp window_closer.cpp ../studio_app/command_run.cpp
  DEPS hullcap_live_take hullcap_report nlohmann_json::nlohmann_json opencv_imgcodecs Eigen3::Eigen X11::X11
  LABELS live TIMEOUT 300)
target_compile_definitions(live_window_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(live_window_test hullcap)
# `hullcap live --rig` from GigE Vision cameras: fake camera processes on loopback in a private
# network namespace, labelled and locked as the GigE capture tests are.
hullcap_add_test(live_rig_test SOURCES live_rig_test.cpp ../capture/namespace_runner.cpp ../studio_app/command_run.cpp
  DEPS hullcap_live_take hullcap_capture hullcap_rigs nlohmann_json::nlohmann_json opencv_core
  TIMEOUT 300 LABELS capture RESOURCE_LOCK camera_streaming)
target_compile_definitions(live_rig_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(live_rig_test hullcap)
