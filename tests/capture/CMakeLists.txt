# Capture tests: pure parts (pixel formats, checksums, profiles, frameset assembly, trigger clock),
# the raw recording (crash replay, full disk), the simulated studio through Aravis fake cameras,
# GigE Vision on loopback in a private network namespace, and a real SIGKILL of a recorder.
set(HULLCAP_CAPTURE_TEST_DEPS hullcap_capture hullcap_session opencv_core opencv_imgproc)

hullcap_add_test(capture_unit_test
  SOURCES pixel_format_test.cpp crc32c_test.cpp capture_profile_test.cpp frameset_assembler_test.cpp
          trigger_clock_test.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} TIMEOUT 60 LABELS capture)

hullcap_add_test(capture_recording_test
  SOURCES recording_test.cpp namespace_runner.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} TIMEOUT 60 LABELS capture)

# 16 cameras at full rate on 2 cores: alone, or a busy neighbour test makes the fake cameras skip slots.
hullcap_add_test(capture_studio_test
  SOURCES simulated_studio_test.cpp namespace_runner.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} TIMEOUT 120 LABELS capture RESOURCE_LOCK camera_streaming RUN_SERIAL)
target_compile_definitions(capture_studio_test PRIVATE HULLCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hullcap_add_test(capture_gige_test
  SOURCES gige_loopback_test.cpp namespace_runner.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} TIMEOUT 120 LABELS capture RESOURCE_LOCK camera_streaming)
# The lost-camera cases run `hullcap record check`, `record to-session`, `key` and `carve` over the take.
target_compile_definitions(capture_gige_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(capture_gige_test hullcap)

add_executable(capture_test_recorder test_recorder.cpp)
target_link_libraries(capture_test_recorder PRIVATE ${HULLCAP_CAPTURE_TEST_DEPS})
hullcap_tsan_test_program(capture_test_recorder)
hullcap_add_test(capture_kill_test
  SOURCES recorder_kill_test.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} TIMEOUT 120 LABELS capture RESOURCE_LOCK camera_streaming)
target_compile_definitions(capture_kill_test PRIVATE HULLCAP_TEST_RECORDER="$<TARGET_FILE:capture_test_recorder>")
add_dependencies(capture_kill_test capture_test_recorder)

hullcap_add_test(capture_sim_test
  SOURCES sim_studio_test.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} hullcap_sim TIMEOUT 120 LABELS capture RESOURCE_LOCK camera_streaming)
target_compile_definitions(capture_sim_test PRIVATE HULLCAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Video files into sessions through OpenCV's FFmpeg backend (videos written by the test itself).
# The reader is the video module (capture/video_file.h), loaded from this build tree.
hullcap_add_test(capture_video_test
  SOURCES video_import_test.cpp video_module_test.cpp
  DEPS ${HULLCAP_CAPTURE_TEST_DEPS} hullcap_sim opencv_videoio nlohmann_json::nlohmann_json TIMEOUT 120 LABELS capture)
add_dependencies(capture_video_test hullcap_video_io)
